"""System tests of the main job: a short mission end to end (launcher, every node its own
process, bag, report), a replay recorded again carrying the same UavState bytes, and the
report page in headless Chromium."""
import os
import shutil
import subprocess
import sys
import time
from collections import Counter

import numpy as np
import pytest
import yaml

from swarm_bringup.bag import open_reader
from swarm_contracts import names
from swarm_contracts.names import is_state_topic
from swarm_contracts.status import BAG_CLOSED, READY, StatusBoard
from uav_agent.state_codec import read_tick

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
SHARED = os.environ.get("SWARM_SHARED", os.path.join(ROOT, "..", "shared"))
# the real-terrain mission shipped with the project: lat/lon targets on SRTM tile N38W115
MISSION_FILE = os.path.join(ROOT, "config", "missions", "nevada.yaml")
MISSION = yaml.safe_load(open(MISSION_FILE))
DEM = os.path.join(SHARED, "terrain", "srtm3", "N38W115.hgt")


@pytest.fixture(scope="module")
def mission_run(tmp_path_factory):
    """`make mission MISSION=config/missions/nevada.yaml TERRAIN=<the SRTM tile>`, into a
    temporary bag folder."""
    tmp = tmp_path_factory.mktemp("mission")
    assert os.path.isfile(DEM), f"the SRTM tile {DEM} is not there (set SWARM_SHARED)"
    started = time.monotonic()
    proc = subprocess.run(
        [sys.executable, "-m", "swarm_bringup.mission", MISSION_FILE, "--terrain", DEM, "--planners", "2",
         "--hosts", "2", "--bags", str(tmp / "bags"), "--log-dir", str(tmp / "logs"), "--timeout", "200"],
        cwd=ROOT, capture_output=True, text=True, timeout=230)
    wall = time.monotonic() - started
    bags = sorted((tmp / "bags").glob(f"*_{MISSION['name']}")) if (tmp / "bags").exists() else []
    return dict(tmp=tmp, proc=proc, wall=wall, bag=str(bags[0]) if bags else None)


def test_short_mission_end_to_end(mission_run):
    proc = mission_run["proc"]
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert mission_run["wall"] < 200.0
    assert "mission: report" in proc.stdout and mission_run["bag"]
    assert os.path.exists(os.path.join(mission_run["bag"], "report", "report.html"))


def test_every_target_is_reached_and_the_result_is_recorded_and_printed_last(mission_run):
    from swarm_bringup.report import read_result
    result = read_result(mission_run["bag"])
    assert result is not None, "no /mission/result in the bag"
    missed = [t for t in result["targets"] if not t["reached"]]
    assert not missed, missed
    assert result["targets_total"] == len(MISSION["targets"]) and result["all_targets_reached"]
    assert result["uavs_total"] == sum(MISSION["subswarm_uavs"]) == result["uavs_home"] and result["uavs_lost"] == 0
    for t in result["targets"]:
        assert 0 < t["first_s"] <= t["last_s"] and t["uavs"] >= 1 and t["closest_m"] <= result["target_radius_m"]
    last = mission_run["proc"].stdout.strip().splitlines()[-1]
    n, uavs = len(MISSION["targets"]), sum(MISSION["subswarm_uavs"])
    assert last.startswith(f"mission: result: SUCCESS: {n}/{n} targets reached, {uavs}/{uavs} UAVs home, 0 lost"), last


def test_bag_opens_with_rosbags_and_mcap_with_every_schema(mission_run):
    from mcap.reader import make_reader
    bag = mission_run["bag"]
    reader = open_reader(bag)
    topics = {c.topic: c for c in reader.connections}
    counts = {c.topic: c.msgcount for c in reader.connections}
    reader.close()
    for needed in (names.PLAN, names.TICK, names.state_topic(0), names.TF_STATIC, names.TERRAIN_MARKERS,
                   names.ROUTE_MARKERS, names.UAV_MARKERS, names.CLOCK):
        assert counts.get(needed, 0) > 0, f"{needed} missing from the bag"
    assert all(c.msgdef.data for c in topics.values())
    mcap_file = [f for f in os.listdir(bag) if f.endswith(".mcap")][0]
    with open(os.path.join(bag, mcap_file), "rb") as handle:
        summary = make_reader(handle).get_summary()
    schemas = {s.name: s for s in summary.schemas.values()}
    assert "swarm_msgs/msg/UavState" in schemas and schemas["swarm_msgs/msg/UavState"].data
    assert all(summary.schemas[ch.schema_id].data for ch in summary.channels.values())


def test_the_bag_in_foxglove_one_time_base_markers_above_ground_no_stale_uavs(mission_run):
    import json

    from rclpy.serialization import deserialize_message

    from swarm_bringup.bag import message_class
    bag = mission_run["bag"]
    reader = open_reader(bag)
    types = {c.topic: c.msgtype for c in reader.connections}
    wall_stamped, arrays = [], []
    for conn, _, data in reader.messages():
        msg = deserialize_message(data, message_class(conn.msgtype))
        headers = [msg.header] if hasattr(msg, "header") else []
        headers += [m.header for m in getattr(msg, "markers", [])] + [t.header for t in getattr(msg, "transforms", [])]
        wall_stamped += [conn.topic for h in headers if h.stamp.sec > 10 ** 7]      # sim time is far below
        if conn.topic == names.UAV_MARKERS:
            arrays.append(msg)
        if conn.topic == names.ROUTE_MARKERS:
            ground = min(m.pose.position.z for m in msg.markers if m.ns in ("targets", "depot"))
    reader.close()
    assert not wall_stamped, f"wall-clock stamps on {sorted(set(wall_stamped))}"
    assert ground > 1400.0          # the tile's lowest ground: markers sit above it, not at z = 0
    assert arrays and all(a.markers[0].action == a.markers[0].DELETEALL for a in arrays)
    flying = [sum(len(m.points) for m in a.markers[1:]) for a in arrays]
    assert max(flying) == sum(MISSION["subswarm_uavs"]) and flying[-1] == 0, flying   # all home: none left
    layout = json.load(open(os.path.join(ROOT, "config", "foxglove", "mission_layout.json")))
    panel = next(v for k, v in layout["configById"].items() if k.startswith("3D!"))
    assert panel["followTf"] == "map" and set(panel["topics"]) <= set(types)
    plotted = [p["value"].split(".")[0] for v in layout["configById"].values() for p in v.get("paths", [])]
    assert plotted and set(plotted) <= set(types)


def state_messages(bag):
    reader = open_reader(bag)
    out = {}
    for conn, _, data in reader.messages():
        if is_state_topic(conn.topic):
            out.setdefault(conn.topic, []).append(bytes(data))
    reader.close()
    return out


def test_replay_recorded_again_carries_the_same_states(mission_run, ros_graph, tmp_path):
    graph, node = ros_graph
    board = StatusBoard(node)           # the recorder's start and closed bag, from its events
    recorder = graph.start("swarm_bringup", names.RECORDER, [
        "--ros-args", "-p", f"output_dir:={tmp_path}", "-p", "bag_name:=replay", "-p", "mission_name:=replay"])
    graph.spin_until(lambda: board.get(names.RECORDER, READY) is not None, "recorder", 30.0,
                     proc=recorder)
    player = subprocess.run([sys.executable, "-m", "swarm_bringup.player", mission_run["bag"],
                             "--rate", "400", "--delay", "3"], env=graph.env, capture_output=True,
                            text=True, timeout=300)
    assert player.returncode == 0, player.stderr
    graph.spin_until(lambda: board.get(names.RECORDER, BAG_CLOSED) is not None,
                     "recorder (closing the bag)", 60.0, allowed_exits={recorder}, proc=recorder)
    original = state_messages(mission_run["bag"])
    replayed = state_messages(str(tmp_path / "replay"))
    assert set(replayed) == set(original)
    # what differs, as (tick, epoch) per topic, with what the player and the recorder said
    # (a list of raw states would hide both in a truncated log)
    differ = {}
    for topic, messages in original.items():
        missing = Counter(messages) - Counter(replayed[topic])
        extra = Counter(replayed[topic]) - Counter(messages)
        if missing or extra:
            differ[topic] = dict(missing=sorted(read_tick(m) for m in missing.elements()),
                                 extra=sorted(read_tick(m) for m in extra.elements()))
    assert not differ, (differ, player.stdout, recorder.log_text()[-1500:])


def chromium():
    path = shutil.which("chromium")
    if path is None and os.geteuid() == 0 and shutil.which("apt-get"):
        subprocess.run(["apt-get", "install", "-y", "-q", "chromium"], check=False,
                       capture_output=True, timeout=900)
        path = shutil.which("chromium")
    return path


def test_report_page_renders_without_console_errors(mission_run, tmp_path):
    browser = chromium()
    assert browser, "Debian chromium is not installed and could not be installed with apt-get"
    page = os.path.join(mission_run["bag"], "report", "report.html")
    shot = tmp_path / "report.png"
    proc = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu",
                           "--enable-logging=stderr", "--v=0", "--window-size=1100,1600",
                           f"--screenshot={shot}", f"file://{page}"],
                          capture_output=True, text=True, timeout=120)
    console = [line for line in proc.stderr.splitlines() if "CONSOLE" in line or "ERR_FILE_NOT_FOUND" in line]
    assert not console, console
    import matplotlib.image
    pixels = matplotlib.image.imread(str(shot))
    assert pixels.shape[0] > 100 and float(np.std(pixels[..., :3])) > 0.02, "blank screenshot"


def screenshot(browser, url, path):
    proc = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr",
                           "--v=0", "--window-size=900,1100", f"--screenshot={path}", url],
                          capture_output=True, text=True, timeout=120)
    console = [line for line in proc.stderr.splitlines() if "CONSOLE" in line or "ERR_FILE_NOT_FOUND" in line]
    import matplotlib.image
    return matplotlib.image.imread(str(path))[..., :3], console


def test_the_animation_plays_offline_and_moves(mission_run, tmp_path):
    browser = chromium()
    assert browser, "Debian chromium is not installed and could not be installed with apt-get"
    report = os.path.join(mission_run["bag"], "report")
    assert "href='animation.html'" in open(os.path.join(report, "report.html")).read()
    page = open(os.path.join(report, "animation.html")).read()
    assert "http://" not in page and "https://" not in page          # nothing fetched from a network
    first, console_a = screenshot(browser, f"file://{report}/animation.html#t=0", tmp_path / "a.png")
    later, console_b = screenshot(browser, f"file://{report}/animation.html#t=300", tmp_path / "b.png")
    assert not console_a and not console_b, console_a + console_b
    assert float(np.std(first)) > 0.02, "blank animation"
    assert float(np.abs(first - later).mean()) > 1e-4, "the frames at 0 s and 300 s are the same"


def test_the_bag_plays_at_the_missions_pace_with_each_sub_swarm_on_the_map(mission_run):
    """Log time is sim time: the bag lasts the simulated time; /swarm/markers every 2 s of
    flight at most; a NavSatFix for every sub-swarm at every marker step it flies; the plan
    as GeoJSON for the Map panel of the shipped layout."""
    import json

    from rclpy.serialization import deserialize_message

    from swarm_bringup.bag import message_class
    bag = mission_run["bag"]
    stages = json.load(open(os.path.join(bag, "stages.json")))
    sim_s, step = stages["clock"]["sim_time_s"], stages["clock"]["step_s"]
    reader = open_reader(bag)
    assert abs((reader.end_time - reader.start_time) / 1e9 - sim_s) <= step
    markers, fixes, geojson = [], {}, None
    for conn, stamp, data in reader.messages():
        if conn.topic == names.UAV_MARKERS:
            msg = deserialize_message(data, message_class(conn.msgtype))
            markers.append((stamp / 1e9, {m.id for m in msg.markers[1:] if m.points}))
        elif conn.topic.endswith("/fix"):
            fix = deserialize_message(data, message_class(conn.msgtype))
            assert 38.0 < fix.latitude < 39.0 and -115.0 < fix.longitude < -114.0 and fix.altitude > 1400.0
            fixes.setdefault(stamp, set()).add(int(conn.topic.split("_")[1].split("/")[0]))
        elif conn.topic == names.MISSION_GEOJSON:
            geojson = json.loads(deserialize_message(data, message_class(conn.msgtype)).geojson)
    types = {c.topic: c.msgtype for c in reader.connections}
    reader.close()
    times = [t for t, _ in markers]
    flying = [t for t, subs in markers if subs]
    assert flying and max(np.diff(times)) <= 2.0 + 1e-9, max(np.diff(times))
    assert times[0] == 0.0 and times[-1] >= flying[-1]
    missing = [(t, subs - fixes.get(round(t * 1e9), set())) for t, subs in markers if subs - fixes.get(round(t * 1e9), set())]
    assert not missing, missing[:5]
    assert {f["properties"]["kind"] for f in geojson["features"]} >= {"route", "target", "depot", "threat_kill"}
    assert types[names.subswarm_fix_topic(0)] == "sensor_msgs/msg/NavSatFix"
    assert types[names.MISSION_GEOJSON] == "foxglove_msgs/msg/GeoJSON"
    # the layout written beside the bag: the shipped one, its 3-D camera on this mission's depot
    layout = json.load(open(os.path.join(bag, "foxglove_layout.json")))
    panel = next(v for k, v in layout["configById"].items() if k.startswith("map!"))
    assert panel["followTopic"] in types
    reader = open_reader(bag)
    plan = next(deserialize_message(data, message_class(conn.msgtype)) for conn, _, data in reader.messages()
                if conn.topic == names.PLAN)
    reader.close()
    camera = layout["configById"]["3D!mission"]["cameraState"]
    assert camera["targetOffset"][:2] == [round(plan.depot.x, 1), round(plan.depot.y, 1)], camera


def test_the_exports_give_the_plans_waypoints_to_a_ground_station_and_a_gis(mission_run):
    import json

    from lxml import etree
    from pymavlink import mavwp

    from swarm_bringup.report import Recording
    from terrain_server.geo import MapFrame
    bag = mission_run["bag"]
    assert "mission: exports: 9 files" in mission_run["proc"].stdout, mission_run["proc"].stdout[-2000:]
    plan = Recording(bag).plan
    frame = MapFrame.of(plan.grid)
    out = os.path.join(bag, "export")
    routes = json.load(open(os.path.join(out, "routes.geojson")))["features"]
    kml = etree.parse(os.path.join(out, "routes.kml"))
    for route in plan.routes:
        xyz = np.array([(w.position.x, w.position.y, w.position.z) for w in route.waypoints])
        loader = mavwp.MAVWPLoader()
        loader.load(os.path.join(out, f"subswarm_{route.subswarm_id}.waypoints"))
        wps = [loader.wp(i) for i in range(2, loader.count() - 1)]
        x, y = frame.to_map(np.array([w.y for w in wps]), np.array([w.x for w in wps]))
        assert np.max(np.hypot(x - xyz[:, 0], y - xyz[:, 1])) <= 1.0
        assert [w.z for w in wps] == xyz[:, 2].tolist() and {w.frame for w in wps} == {0}
        qgc = json.load(open(os.path.join(out, f"subswarm_{route.subswarm_id}.plan")))
        assert [i["params"][6] for i in qgc["mission"]["items"][1:-1]] == xyz[:, 2].tolist()
        feature = next(f for f in routes if f["properties"].get("subswarm_id") == route.subswarm_id
                       and f["properties"]["kind"] == "route")
        coords = np.array(feature["geometry"]["coordinates"])
        x, y = frame.to_map(coords[:, 0], coords[:, 1])
        assert np.max(np.hypot(x - xyz[:, 0], y - xyz[:, 1])) <= 1.0 and coords[:, 2].tolist() == xyz[:, 2].tolist()
    assert len([p for p in kml.iter("{http://www.opengis.net/kml/2.2}Placemark")]) > len(plan.routes)
