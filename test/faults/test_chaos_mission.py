"""Faults during the main job itself: `mission --chaos SEED` kills a planner while the router
plans, restarts the terrain server and SIGKILLs one agent host mid-flight, each on the
mission's own progress. The mission still finishes: its exit status says INCOMPLETE (3),
/mission/result names the lost UAVs (exactly the killed host's) and which targets were
reached, the bag holds every surviving UAV's every tick up to the end and reads with rosbags
and the mcap library, and the report is written. `make test-faults` runs every fault on the
default mission; `make test` the host fault on a short mission."""
import json
import os
import subprocess
import sys

import pytest
import yaml

from swarm_bringup.bag import open_reader
from swarm_contracts import names
from swarm_contracts.exits import EXIT_INCOMPLETE
from swarm_contracts.names import is_state_topic
from uav_agent.ros_io import state_record

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCALE = float(os.environ.get("SWARM_FUZZ_SCALE", "1"))
SHORT = {
    "name": "chaos", "depot": {"x": 6000.0, "y": 5000.0},
    "targets": [{"x": 9000.0, "y": 8000.0}, {"x": 4000.0, "y": 8500.0}, {"x": 9500.0, "y": 4000.0},
                {"x": 3000.0, "y": 4000.0}],
    "vehicles": {"capacity": 2}, "subswarm_uavs": [8, 6],
    "router": {"population": 6, "generations": 3, "seed": 1},
    "simulation": {"schedule": "warp", "duration_s": 900.0, "formation": {"swarmHeight": 1}},
}
SHORT_TERRAIN = dict(terrain_source="synthetic", cell_size=250.0, synthetic_rows=48, synthetic_cols=48,
                     synthetic_relief=300.0, synthetic_base=200.0, synthetic_seed=5, threats_file="",
                     clearance=60.0, hideability_radius=1000.0)


@pytest.fixture(scope="module")
def chaos_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("chaos")
    if SCALE < 1.0:
        (tmp / "mission.yaml").write_text(yaml.safe_dump(SHORT))
        (tmp / "terrain.yaml").write_text(yaml.safe_dump({"terrain_server": {"ros__parameters": dict(
            SHORT_TERRAIN, layer_cache_dir=str(tmp / "cache"))}}))
        mission, faults = str(tmp / "mission.yaml"), "host"
        extra = ["--terrain-config", str(tmp / "terrain.yaml")]
    else:
        mission, faults, extra = os.path.join(ROOT, "config", "missions", "default.yaml"), "planner,terrain,host", []
    proc = subprocess.run([sys.executable, "-m", "swarm_bringup.mission", mission, "--planners", "2", "--hosts", "2",
                           "--chaos", "7", "--chaos-faults", faults, "--bags", str(tmp / "bags"),
                           "--log-dir", str(tmp / "logs"), "--timeout", "1200", *extra],
                          cwd=ROOT, capture_output=True, text=True, timeout=1300)
    bags = sorted((tmp / "bags").iterdir()) if (tmp / "bags").exists() else []
    return dict(proc=proc, bag=str(bags[0]) if bags else None, faults=faults.split(","), logs=str(tmp / "logs"))


def test_the_chaos_mission_finishes_and_says_what_it_lost(chaos_run):
    proc, bag = chaos_run["proc"], chaos_run["bag"]
    out = proc.stdout + proc.stderr
    assert proc.returncode == EXIT_INCOMPLETE, out[-4000:]        # it flew; its result is INCOMPLETE
    assert bag and os.path.exists(os.path.join(bag, "report", "report.html")), out[-3000:]
    stages = json.load(open(os.path.join(bag, "stages.json")))
    injected = stages["chaos"]["injected"]
    assert [f["fault"] for f in injected] == chaos_run["faults"], injected
    from swarm_bringup.report import read_result
    result = read_result(bag)
    host = next(f for f in injected if f["fault"] == "host")
    k = int(host["host"].rsplit("_", 1)[1])
    per = -(-result["uavs_total"] // 2)
    assert result["lost_uav_ids"] == list(range(k * per, min((k + 1) * per, result["uavs_total"])))
    assert result["uavs_lost"] == len(result["lost_uav_ids"]) > 0
    last = proc.stdout.strip().splitlines()[-1]
    assert last.startswith("mission: result: INCOMPLETE") and f"{result['uavs_lost']} lost (UAVs" in last, last
    if "planner" in chaos_run["faults"]:       # the router's pool, as it said when its plan was ready
        assert stages["router"]["pool"]["redispatched"] >= 1, stages["router"]


def test_the_chaos_bag_holds_every_surviving_uav_at_every_tick(chaos_run):
    from mcap.reader import make_reader

    from swarm_bringup.report import read_result
    bag = chaos_run["bag"]
    lost = set(read_result(bag)["lost_uav_ids"])
    reader = open_reader(bag)
    ticks, final_mode, count = {}, {}, 0
    states = [c for c in reader.connections if is_state_topic(c.topic)]
    ends = [c for c in reader.connections if c.topic == names.TICK]
    for _, _, data in reader.messages(connections=states):
        uav, tick, *_, mode = state_record(bytes(data))
        ticks.setdefault(uav, set()).add(tick)
        if tick >= max(ticks[uav]):
            final_mode[uav] = mode
        count += 1
    from rclpy.serialization import deserialize_message

    from swarm_msgs.msg import Tick, UavState
    end_tick = max(deserialize_message(bytes(d), Tick).tick for _, _, d in reader.messages(connections=ends))
    reader.close()
    survivors = sorted(set(ticks) - lost)
    assert survivors and lost
    stages = json.load(open(os.path.join(bag, "stages.json")))
    assert stages["states_never_recorded"] == 0, stages           # as the recorder said when it closed the bag
    for uav in survivors:
        seen = ticks[uav]
        assert seen == set(range(max(seen) + 1)), f"UAV {uav}: ticks missing from the bag"
        assert max(seen) == end_tick or final_mode[uav] == UavState.MODE_FINISHED, (uav, max(seen), end_tick)
    mcap_file = next(f for f in os.listdir(bag) if f.endswith(".mcap"))
    with open(os.path.join(bag, mcap_file), "rb") as handle:
        topics = [c.topic for c in states]
        assert sum(1 for _ in make_reader(handle).iter_messages(topics=topics)) == count
