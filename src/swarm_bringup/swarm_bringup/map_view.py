"""The mission on a map, for Foxglove's Map panel: each sub-swarm's position as a
sensor_msgs/NavSatFix and the plan (routes in force, targets, depot, threat rings) as a
foxglove_msgs/GeoJSON, placed by the plan's grid (terrain_server.geo)."""
import json

import numpy as np
from sensor_msgs.msg import NavSatFix, NavSatStatus

from foxglove_msgs.msg import GeoJSON
from terrain_server.geo import MapFrame

from .export_bag import plan_mission, routes_of
from .exports import routes_geojson


class MapView:
    def __init__(self, frame: MapFrame):
        self.frame = frame

    @classmethod
    def of_plan(cls, plan):
        """The view of a plan on a georeferenced grid; None on synthetic terrain."""
        frame = MapFrame.of(plan.grid)
        return cls(frame) if frame is not None else None

    def geojson(self, plan) -> GeoJSON:
        """The routes in force (every route of this plan or revision), targets, depot, threats."""
        mission = plan_mission(plan, routes_of(plan, int(plan.revision), int(plan.in_force_tick)))
        return GeoJSON(geojson=json.dumps(routes_geojson(mission, self.frame)))

    def fixes(self, states, stamp):
        """(sub-swarm, NavSatFix) of each sub-swarm with UAVs in `states`: their centroid, at
        their mean altitude. The altitude is AMSL (the DEM's heights), not ellipsoidal: the
        geoid is not applied."""
        groups = {}
        for s in states:
            groups.setdefault(int(s.subswarm_id), []).append((s.position.x, s.position.y, s.position.z))
        subs = sorted(groups)
        centres = np.array([np.mean(np.asarray(groups[k], float), axis=0) for k in subs]).reshape(-1, 3)
        lons, lats = self.frame.to_lonlat(centres[:, 0], centres[:, 1])    # one transform per tick
        out = []
        for sub, lon, lat, z in zip(subs, lons, lats, centres[:, 2]):
            fix = NavSatFix(latitude=float(lat), longitude=float(lon), altitude=float(z),
                            status=NavSatStatus(status=NavSatStatus.STATUS_FIX, service=NavSatStatus.SERVICE_GPS),
                            position_covariance_type=NavSatFix.COVARIANCE_TYPE_UNKNOWN)
            fix.header.stamp = stamp
            fix.header.frame_id = f"subswarm_{sub}"
            out.append((sub, fix))
        return out
