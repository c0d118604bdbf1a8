"""The exports (exports.py) read back by other tools' readers: MAVLink waypoint files by
pymavlink, QGroundControl plans and GeoJSON as JSON, KML by lxml. Every waypoint within a
metre of the plan, its altitude exactly the plan's, in a stated frame."""
import json

import numpy as np
import pytest
from lxml import etree

from swarm_bringup.exports import (
    ALTITUDE_FRAME,
    MAV_CMD_NAV_RETURN_TO_LAUNCH,
    MAV_CMD_NAV_TAKEOFF,
    MAV_CMD_NAV_WAYPOINT,
    MAV_FRAME_GLOBAL,
    ExportMission,
    ExportRoute,
    write_exports,
)
from terrain_server.geo import MapFrame
from terrain_server.grid import Grid

GRIDS = [Grid(100, 100, 750.0, crs="EPSG:32611", crs_origin_x=675403.8, crs_origin_y=4210106.6),
         Grid(100, 100, 750.0, crs="EPSG:32733", crs_origin_x=300000.0, crs_origin_y=6200000.0)]
KML = "{http://www.opengis.net/kml/2.2}"


def mission():
    rng = np.random.default_rng(5)
    routes = []
    for k in range(2):
        pts = np.column_stack([rng.uniform(5000, 70000, 9), rng.uniform(5000, 70000, 9),
                               1800.0 + rng.uniform(0, 900, 9).astype(np.float32)])
        pts[-1] = pts[0]
        routes.append(ExportRoute(k, 6 + k, pts, [-1, 2 * k, -1, -1, 2 * k + 1, -1, -1, -1, -1], cost=1e4 * (k + 1),
                                  risk=3.5, length_m=5e4))
    revised = ExportRoute(1, 7, routes[1].points[3:].copy(), routes[1].target_at[3:], revision=1, in_force_tick=400)
    tracks = {u: (u % 2, np.column_stack([np.linspace(6000, 9000, 5), np.linspace(6000, 7000, 5),
                                          np.full(5, 2000.0)])) for u in range(4)}
    return ExportMission("m", (routes[0].points[0, 0], routes[0].points[0, 1], 1933.7008056640625),
                         rng.uniform(5000, 70000, (4, 2)), routes + [revised],
                         [dict(name="sam", x=30000.0, y=30000.0, detect_radius=6000.0, kill_radius=2500.0,
                               lethality=0.5)], 150.0, {0: True}, tracks)


def off_by_m(frame, lon, lat, x, y):
    mx, my = frame.to_map(np.asarray(lon, float), np.asarray(lat, float))
    return float(np.max(np.hypot(mx - x, my - y)))


@pytest.mark.parametrize("grid", GRIDS)
def test_mavlink_waypoints_read_by_pymavlink_give_the_plan(grid, tmp_path):
    from pymavlink import mavwp
    m, frame = mission(), MapFrame.of(grid)
    write_exports(m, frame, tmp_path, ["mavlink"])
    for route in m.take_off_routes():
        loader = mavwp.MAVWPLoader()
        assert loader.load(str(tmp_path / f"subswarm_{route.subswarm_id}.waypoints")) == len(route.points) + 3
        items = [loader.wp(i) for i in range(loader.count())]
        assert all(w.frame == MAV_FRAME_GLOBAL for w in items)           # every altitude AMSL, stated
        home, takeoff, rtl, wps = items[0], items[1], items[-1], items[2:-1]
        assert takeoff.command == MAV_CMD_NAV_TAKEOFF and rtl.command == MAV_CMD_NAV_RETURN_TO_LAUNCH
        assert home.z == m.depot[2] and takeoff.z == route.points[0, 2]
        assert all(w.command == MAV_CMD_NAV_WAYPOINT for w in wps)
        assert off_by_m(frame, [w.y for w in wps], [w.x for w in wps], route.points[:, 0], route.points[:, 1]) <= 1.0
        assert [w.z for w in wps] == route.points[:, 2].tolist()
        assert [w.param2 > 0 for w in wps] == [t >= 0 for t in route.target_at]   # targets: acceptance radius


@pytest.mark.parametrize("grid", GRIDS)
def test_qgc_plans_give_the_plan_with_absolute_altitudes(grid, tmp_path):
    m, frame = mission(), MapFrame.of(grid)
    write_exports(m, frame, tmp_path, ["qgc"])
    for route in m.take_off_routes():
        doc = json.loads((tmp_path / f"subswarm_{route.subswarm_id}.plan").read_text())
        assert doc["fileType"] == "Plan" and doc["mission"]["plannedHomePosition"][2] == m.depot[2]
        items = doc["mission"]["items"]
        assert all(i["frame"] == MAV_FRAME_GLOBAL and i["AltitudeMode"] == 2 for i in items)
        wps = items[1:-1]
        assert off_by_m(frame, [i["params"][5] for i in wps], [i["params"][4] for i in wps],
                        route.points[:, 0], route.points[:, 1]) <= 1.0
        assert [i["params"][6] for i in wps] == route.points[:, 2].tolist()


@pytest.mark.parametrize("grid", GRIDS)
def test_geojson_and_kml_give_every_route_and_the_threat_rings(grid, tmp_path):
    m, frame = mission(), MapFrame.of(grid)
    write_exports(m, frame, tmp_path, ["geojson", "kml"])
    doc = json.loads((tmp_path / "routes.geojson").read_text())
    routes = [f for f in doc["features"] if f["properties"]["kind"] == "route"]
    assert len(routes) == len(m.routes)
    for feature, route in zip(routes, m.routes):
        coords = np.array(feature["geometry"]["coordinates"])
        assert off_by_m(frame, coords[:, 0], coords[:, 1], route.points[:, 0], route.points[:, 1]) <= 1.0
        assert coords[:, 2].tolist() == route.points[:, 2].tolist()
        assert feature["properties"]["altitude_frame"] == ALTITUDE_FRAME
        assert feature["properties"]["target_ids"] == route.target_ids
        assert feature["properties"]["revision"] == route.revision
    kill = next(f for f in doc["features"] if f["properties"]["kind"] == "threat_kill")
    ring = np.array(kill["geometry"]["coordinates"][0])
    rx, ry = frame.to_map(ring[:, 0], ring[:, 1])
    assert np.allclose(np.hypot(rx - 30000.0, ry - 30000.0), 2500.0, atol=0.01)
    tracks = json.loads((tmp_path / "tracks.geojson").read_text())["features"]
    assert len(tracks) == 4 and all(f["properties"]["altitude_frame"] == ALTITUDE_FRAME for f in tracks)

    tree = etree.parse(str(tmp_path / "routes.kml"))
    lines = [p for p in tree.iter(f"{KML}Placemark") if "route" in p.findtext(f"{KML}name")]
    assert len(lines) == len(m.routes)
    for placemark, route in zip(lines, m.routes):
        line = placemark.find(f"{KML}LineString")
        assert line.findtext(f"{KML}altitudeMode") == "absolute"
        coords = np.array([[float(v) for v in c.split(",")] for c in line.findtext(f"{KML}coordinates").split()])
        assert off_by_m(frame, coords[:, 0], coords[:, 1], route.points[:, 0], route.points[:, 1]) <= 1.0
        assert coords[:, 2].tolist() == route.points[:, 2].tolist()
