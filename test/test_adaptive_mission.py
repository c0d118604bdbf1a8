"""System test of the adaptive mission through the ROS graph: a short mission whose swarm
searches an area, finds a target of opportunity, meets a pop-up threat, has UAVs shot down
by a known threat (attrition) and loses a sub-swarm, re-tasked in flight by the router at the clock's
checkpoints (plan revisions on /mission/revisions), in both clock schedules. The
batch engine, given the bag's take-off plan, revisions and losses at their ticks, flies the
same trajectories (every UAV, every recorded step), and the result names what was dropped."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import yaml
from small_terrain import write_small_terrain

from swarm_bringup.adaptive import graph_deviation, replay
from swarm_bringup.report import Recording, read_result
from swarm_msgs.msg import Waypoint
from terrain_server.scenario import build_terrain
from terrain_server.summary import settings_from_yaml

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
MISSION = {
    "name": "adaptive_short", "depot": {"x": 6000.0, "y": 5000.0},
    "targets": [{"x": 9000.0, "y": 8000.0}, {"x": 4000.0, "y": 8500.0}, {"x": 9500.0, "y": 4000.0},
                {"x": 3000.0, "y": 4000.0}, {"x": 6500.0, "y": 9500.0},
                {"x": 6800.0, "y": 6000.0, "value": 2.0, "hidden": True}],
    "vehicles": {"capacity": 4}, "subswarm_uavs": [8, 6],
    "weights": {"alpha": 1.0, "beta": 1.0, "delta": 1000.0, "lambda_kill": 3000.0, "omega": 1.0},
    "router": {"population": 6, "generations": 3, "seed": 1},
    "adaptive": {"sensor_range_m": 1500.0, "attrition": True},
    "threats": [{"name": "popup", "x": 5200.0, "y": 7600.0, "antenna_height": 10.0, "detect_radius": 1800.0,
                 "kill_radius": 600.0, "lethality": 0.8, "hidden": True},
                {"name": "guard", "x": 9500.0, "y": 3000.0, "antenna_height": 10.0, "detect_radius": 2500.0,
                 "kill_radius": 1200.0, "lethality": 0.9}],
    "events": [{"kind": "lose_subswarm", "subswarm": 1, "at_s": 200.0}],
    "search_areas": [{"x": 7000.0, "y": 2000.0, "radius_m": 500.0}],
    "simulation": {"schedule": "warp", "duration_s": 1200.0, "formation": {"swarmHeight": 1}},
}


@pytest.fixture(scope="module")
def terrain_file(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("adaptive")
    write_small_terrain(tmp)
    (tmp / "mission.yaml").write_text(yaml.safe_dump(MISSION))
    return tmp


@pytest.fixture(scope="module", params=["warp", "lockstep"])
def flight(request, terrain_file):
    tmp = terrain_file
    bags = tmp / f"bags_{request.param}"
    proc = subprocess.run(
        [sys.executable, "-m", "swarm_bringup.mission", str(tmp / "mission.yaml"), "--planners", "2",
         "--hosts", "2", "--terrain-config", str(tmp / "terrain.yaml"), "--bags", str(bags),
         "--log-dir", str(tmp / f"logs_{request.param}"), "--timeout", "240", "--no-report",
         "--schedule", request.param],
        cwd=ROOT, capture_output=True, text=True, timeout=280)
    found = sorted(bags.glob("*_adaptive_short")) if bags.exists() else []
    assert found, proc.stdout[-3000:] + proc.stderr[-3000:]
    return dict(proc=proc, bag=str(found[0]), schedule=request.param)


def test_the_swarm_is_re_tasked_in_flight(flight):
    proc = flight["proc"]
    assert proc.returncode in (0, 3), proc.stdout[-3000:] + proc.stderr[-3000:]
    rec = Recording(flight["bag"])
    causes = [r.cause for r in rec.revisions]
    assert len(rec.revisions) >= 2, causes
    assert any("target_found" in c for c in causes) and any("subswarm_gone" in c for c in causes), causes
    assert [r.revision for r in rec.revisions] == list(range(1, len(rec.revisions) + 1))
    assert "search" in rec.revisions[0].cause.split("+"), causes          # at the first checkpoint
    centres = [(w.position.x, w.position.y) for r in rec.revisions[0].routes for w in r.waypoints
               if w.target_id == Waypoint.SEARCH_AREA]
    assert centres == [(7000.0, 2000.0)], centres                         # flown over, as no target
    assert all(0 <= r.replan_latency_s < 30.0 for r in rec.revisions)
    result = read_result(flight["bag"])
    found = [t for t in result["targets"] if t["target_id"] == 5]
    assert found and (found[0]["reached"] or found[0]["dropped"]), result["targets"]
    assert result["uavs_lost_event"] == MISSION["subswarm_uavs"][1]        # the scripted loss of sub-swarm 1
    assert result["uavs_lost"] == result["uavs_lost_event"] + result["uavs_lost_threat"] and not result["uavs_lost_host"]
    assert result["uavs_lost_threat"] > 0, "no UAV was shot down near the guard threat"     # attrition in the graph
    assert any("threat_revealed" in c for c in causes), causes                             # the pop-up threat
    assert [t.name for t in rec.plan.threats] == ["guard"]              # the take-off plan knows no pop-up
    revealed = [r for r in rec.revisions if "threat_revealed" in r.cause]
    assert "popup" in [t.name for t in revealed[0].threats]
    last = proc.stdout.strip().splitlines()[-1]
    assert last.startswith("mission: result: ")
    with open(os.path.join(flight["bag"], "stages.json")) as handle:
        assert json.load(handle)["states_never_recorded"] == 0     # every state across the revisions


def test_the_batch_engine_given_the_same_revisions_flies_the_same_trajectories(flight, terrain_file):
    os.chdir(ROOT)
    settings, _ = settings_from_yaml(str(terrain_file / "terrain.yaml"))
    terrain = build_terrain(settings)
    elevation = terrain.elevation.astype(np.float32).astype(np.float64)    # as GetTerrain serves it
    rec = Recording(flight["bag"])
    batch = replay(rec, (elevation, terrain.grid), optimistic=flight["schedule"] == "warp")
    assert len(batch.revisions) == len(rec.revisions) >= 2
    worst, compared, missing = graph_deviation(rec, batch)
    assert compared > 1000 and missing == 0
    assert worst == 0.0, f"graph and batch differ by {worst} m"
