"""A mission's plan and flight in the formats other tools load: GeoJSON (RFC 7946) and KML
for a GIS, a QGroundControl .plan and a MAVLink waypoint file (QGC WPL 110) per sub-swarm
for a ground station or an autopilot (PX4, ArduPilot).

Every position goes through terrain_server.geo's MapFrame (the grid's CRS and origin).
Altitudes are the routes' own (terrain following included), in metres above mean sea level
(the DEM's vertical datum), and every format says so: GeoJSON `altitude_frame`, KML
altitudeMode absolute, MAVLink frame 0 (MAV_FRAME_GLOBAL, AMSL) on every item."""
import json
import math
from dataclasses import dataclass, field
from xml.sax.saxutils import escape

import numpy as np

from uav_agent.targets import TARGET_RADIUS_M

ALTITUDE_FRAME = "AMSL"             # metres above mean sea level (the DEM's heights)
MAV_FRAME_GLOBAL = 0                # MAVLink: lat/lon WGS84, altitude AMSL
MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_NAV_RETURN_TO_LAUNCH = 20
MAV_CMD_NAV_TAKEOFF = 22
QGC_ALTITUDE_ABSOLUTE = 2           # QGroundControl's AltitudeMode: absolute (AMSL)
QGC_FIRMWARE_GENERIC = 0
QGC_VEHICLE_FIXED_WING = 1
RING_VERTICES = 72


@dataclass
class ExportRoute:
    """One sub-swarm's route of one plan revision, in map metres (z AMSL)."""
    subswarm_id: int
    num_uavs: int
    points: np.ndarray                  # (n, 3) x, y, z
    target_at: list                     # per point: the target id served there, or -1
    revision: int = 0
    in_force_tick: int = 0
    cost: float = math.nan
    risk: float = math.nan
    length_m: float = math.nan

    @property
    def target_ids(self):
        return [t for t in self.target_at if t >= 0]


@dataclass
class ExportMission:
    """What the exports say about a mission (all in map metres; converted on the way out)."""
    name: str
    depot: tuple                        # (x, y, ground AMSL)
    targets: np.ndarray                 # (n, 2)
    routes: list                        # ExportRoute, take-off plan (revision 0) first
    threats: list = field(default_factory=list)   # dicts: name, x, y, detect_radius, kill_radius, lethality
    target_radius_m: float = TARGET_RADIUS_M
    reached: dict = field(default_factory=dict)   # target id -> True / False (from the result)
    tracks: dict = field(default_factory=dict)    # uav -> (subswarm, (m, 3) positions)
    track_period_s: float = 10.0

    def take_off_routes(self):
        return [r for r in self.routes if r.revision == 0]


def _lonlat(frame, xy):
    xy = np.asarray(xy, float).reshape(-1, 2)
    lon, lat = frame.to_lonlat(xy[:, 0], xy[:, 1])
    return np.column_stack([lon, lat])


def _depot_lonlat(m, frame):
    """(lon, lat) of the depot, home of every sub-swarm."""
    (lon, lat), = _lonlat(frame, [m.depot[:2]])
    return float(lon), float(lat)


def _coords(frame, points):
    """[[lon, lat, alt], ...] of (n, 3) map points: degrees to 9 decimals (a tenth of a
    millimetre), altitudes exactly the plan's."""
    points = np.asarray(points, float)
    ll = _lonlat(frame, points[:, :2])
    return [[round(float(a), 9), round(float(b), 9), float(z)] for (a, b), z in zip(ll, points[:, 2])]


def ring(x, y, radius, vertices=RING_VERTICES):
    """A circle around (x, y) in map metres, closed."""
    a = np.linspace(0.0, 2 * math.pi, vertices + 1)
    return np.column_stack([x + radius * np.cos(a), y + radius * np.sin(a)])


def routes_geojson(m: ExportMission, frame) -> dict:
    """Routes (every revision), targets, depot and threat rings as a FeatureCollection."""
    features = []
    for r in m.routes:
        features.append(_feature("LineString", _coords(frame, r.points), kind="route", subswarm_id=r.subswarm_id,
                                 num_uavs=r.num_uavs, revision=r.revision, in_force_tick=r.in_force_tick,
                                 target_ids=r.target_ids, cost=_finite(r.cost), risk=_finite(r.risk),
                                 length_m=_finite(r.length_m), altitude_frame=ALTITUDE_FRAME))
    for t, (x, y) in enumerate(m.targets):
        (lon, lat), = _lonlat(frame, [(x, y)])
        features.append(_feature("Point", [round(lon, 9), round(lat, 9)], kind="target", target_id=t,
                                 radius_m=m.target_radius_m, reached=m.reached.get(t)))
    lon, lat = _depot_lonlat(m, frame)
    features.append(_feature("Point", [round(lon, 9), round(lat, 9), float(m.depot[2])], kind="depot",
                             altitude_frame=ALTITUDE_FRAME))
    for threat in m.threats:
        for ring_kind in ("detect", "kill"):
            radius = threat[f"{ring_kind}_radius"]
            outline = [[round(a, 9), round(b, 9)] for a, b in _lonlat(frame, ring(threat["x"], threat["y"], radius))]
            features.append(_feature("Polygon", [outline], kind=f"threat_{ring_kind}", name=threat["name"],
                                     radius_m=radius, lethality=threat["lethality"]))
    return {"type": "FeatureCollection", "name": m.name, "features": features}


def tracks_geojson(m: ExportMission, frame) -> dict:
    features = [_feature("LineString", _coords(frame, pts), kind="track", uav_id=int(uav), subswarm_id=int(sub),
                         period_s=m.track_period_s, altitude_frame=ALTITUDE_FRAME)
                for uav, (sub, pts) in sorted(m.tracks.items()) if len(pts) >= 2]
    return {"type": "FeatureCollection", "name": f"{m.name} tracks", "features": features}


def _feature(geometry_type, coordinates, **properties):
    return {"type": "Feature", "geometry": {"type": geometry_type, "coordinates": coordinates},
            "properties": properties}


def _finite(v):
    return float(v) if v is not None and math.isfinite(v) else None


def routes_kml(m: ExportMission, frame) -> str:
    """Routes, targets, depot, threat rings and tracks as one KML document (altitudes
    absolute, that is AMSL, on every geometry that has one)."""
    def line(coords, absolute=True):
        text = " ".join(f"{p[0]:.9f},{p[1]:.9f},{float(p[2])!r}" for p in coords)
        mode = "absolute" if absolute else "clampToGround"
        return f"<LineString><altitudeMode>{mode}</altitudeMode><coordinates>{text}</coordinates></LineString>"

    def placemark(name, geometry, description=""):
        return (f"<Placemark><name>{escape(name)}</name><description>{escape(description)}</description>"
                f"{geometry}</Placemark>")
    parts = []
    for r in m.routes:
        parts.append(placemark(f"sub-swarm {r.subswarm_id} route (revision {r.revision})", line(_coords(frame, r.points)),
                               f"targets {r.target_ids}; {r.num_uavs} UAVs; cost {r.cost:.0f}; risk {r.risk:.1f}; "
                               f"length {r.length_m:.0f} m; altitudes {ALTITUDE_FRAME}"))
    for t, (x, y) in enumerate(m.targets):
        (lon, lat), = _lonlat(frame, [(x, y)])
        parts.append(placemark(f"target {t}", f"<Point><coordinates>{lon:.9f},{lat:.9f}</coordinates></Point>"))
    lon, lat = _depot_lonlat(m, frame)
    parts.append(placemark("depot", f"<Point><altitudeMode>absolute</altitudeMode><coordinates>{lon:.9f},{lat:.9f},"
                                    f"{float(m.depot[2])!r}</coordinates></Point>"))
    for threat in m.threats:
        for ring_kind in ("detect", "kill"):
            outline = [[a, b, 0.0] for a, b in _lonlat(frame, ring(threat["x"], threat["y"], threat[f"{ring_kind}_radius"]))]
            parts.append(placemark(f"{threat['name']} {ring_kind} ring", line(outline, absolute=False),
                                   f"radius {threat[f'{ring_kind}_radius']:.0f} m, lethality {threat['lethality']}"))
    for uav, (sub, pts) in sorted(m.tracks.items()):
        if len(pts) >= 2:
            parts.append(placemark(f"UAV {uav} track", line(_coords(frame, pts)), f"sub-swarm {sub}, every "
                                   f"{m.track_period_s:g} s of flight"))
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<kml xmlns="http://www.opengis.net/kml/2.2"><Document>'
            f"<name>{escape(m.name)}</name>" + "".join(parts) + "</Document></kml>\n")


def mission_items(route: ExportRoute, m: ExportMission, frame):
    """The MAVLink mission of one sub-swarm's take-off route: (command, frame, params 1-4,
    lat, lon, alt AMSL): take-off over home to the route's first altitude, every route
    waypoint (a target's with the target radius as its acceptance radius), return to launch."""
    ll = _lonlat(frame, route.points[:, :2])
    home_lon, home_lat = _depot_lonlat(m, frame)
    items = [(MAV_CMD_NAV_TAKEOFF, MAV_FRAME_GLOBAL, (0.0, 0.0, 0.0, 0.0), home_lat, home_lon, float(route.points[0, 2]))]
    for (lon, lat), z, target in zip(ll, route.points[:, 2], route.target_at):
        acceptance = float(m.target_radius_m) if target >= 0 else 0.0
        items.append((MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL, (0.0, acceptance, 0.0, 0.0), float(lat), float(lon), float(z)))
    items.append((MAV_CMD_NAV_RETURN_TO_LAUNCH, MAV_FRAME_GLOBAL, (0.0, 0.0, 0.0, 0.0), 0.0, 0.0, 0.0))
    return items


def mavlink_waypoints(route: ExportRoute, m: ExportMission, frame) -> str:
    """QGC WPL 110: line 0 is home (AMSL ground at the depot), then the mission items."""
    home_lon, home_lat = _depot_lonlat(m, frame)
    rows = [(0, 1, MAV_FRAME_GLOBAL, MAV_CMD_NAV_WAYPOINT, 0.0, 0.0, 0.0, 0.0, home_lat, home_lon, float(m.depot[2]), 1)]
    for k, (cmd, fr, params, lat, lon, alt) in enumerate(mission_items(route, m, frame), start=1):
        rows.append((k, 0, fr, cmd, *params, lat, lon, alt, 1))
    lines = ["QGC WPL 110"]
    for r in rows:
        lines.append("\t".join([str(r[0]), str(r[1]), str(r[2]), str(r[3])] + [f"{v:g}" for v in r[4:8]]
                               + [f"{r[8]:.9f}", f"{r[9]:.9f}", repr(float(r[10])), str(r[11])]))
    return "\n".join(lines) + "\n"


def qgc_plan(route: ExportRoute, m: ExportMission, frame, cruise_speed=None) -> dict:
    """A QGroundControl .plan (JSON) of one sub-swarm's take-off route, altitudes absolute."""
    home_lon, home_lat = _depot_lonlat(m, frame)
    items = []
    for k, (cmd, fr, params, lat, lon, alt) in enumerate(mission_items(route, m, frame), start=1):
        located = cmd != MAV_CMD_NAV_RETURN_TO_LAUNCH
        items.append({"type": "SimpleItem", "doJumpId": k, "command": cmd, "frame": fr, "autoContinue": True,
                      "AltitudeMode": QGC_ALTITUDE_ABSOLUTE, "Altitude": alt, "AMSLAltAboveTerrain": None,
                      "params": [*params, round(lat, 9) if located else 0, round(lon, 9) if located else 0, alt]})
    mission = {"version": 2, "firmwareType": QGC_FIRMWARE_GENERIC, "vehicleType": QGC_VEHICLE_FIXED_WING,
               "globalPlanAltitudeMode": QGC_ALTITUDE_ABSOLUTE,
               "plannedHomePosition": [round(home_lat, 9), round(home_lon, 9), float(m.depot[2])],
               "items": items}
    if cruise_speed:
        mission["cruiseSpeed"] = float(cruise_speed)
    return {"fileType": "Plan", "version": 1, "groundStation": "swarm_bringup (QGroundControl plan format)",
            "mission": mission, "geoFence": {"version": 2, "circles": [], "polygons": []},
            "rallyPoints": {"version": 2, "points": []}}


FORMATS = ("geojson", "kml", "qgc", "mavlink")


def write_exports(m: ExportMission, frame, out_dir, formats=FORMATS) -> list:
    """Write the files of `formats` into out_dir; returns their paths."""
    import os
    os.makedirs(out_dir, exist_ok=True)
    written = []

    def put(name, text):
        path = os.path.join(out_dir, name)
        with open(path, "w") as handle:
            handle.write(text)
        written.append(path)
    if "geojson" in formats:
        put("routes.geojson", json.dumps(routes_geojson(m, frame), indent=1))
        put("tracks.geojson", json.dumps(tracks_geojson(m, frame)))
    if "kml" in formats:
        put("routes.kml", routes_kml(m, frame))
    for r in m.take_off_routes():
        if "qgc" in formats:
            put(f"subswarm_{r.subswarm_id}.plan", json.dumps(qgc_plan(r, m, frame), indent=1))
        if "mavlink" in formats:
            put(f"subswarm_{r.subswarm_id}.waypoints", mavlink_waypoints(r, m, frame))
    return written
