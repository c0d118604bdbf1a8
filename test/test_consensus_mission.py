"""System test of re-tasking by consensus through the ROS graph, with no router in the loop:
a short mission (`adaptive.allocation: consensus`) whose sub-swarm 1 is lost by a scripted
event, flown with the router SIGKILLed after take-off (`--chaos-faults router`). The world
node judges the checkpoints; the surviving lead learns of the loss by its silence and takes
its targets over. The batch engine's consensus flight of the same mission decides the same
revisions at the same ticks and serves the same targets, and the bag replayed by the batch
engine with its revisions flies the same trajectories."""
import json
import os
import subprocess
import sys

import pytest
import yaml
from small_terrain import write_small_terrain

from swarm_bringup.adaptive import fly, graph_against_batch, load_inputs
from swarm_bringup.report import Recording, read_result

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
MISSION = {
    "name": "consensus_short", "depot": {"x": 6000.0, "y": 5000.0},
    "targets": [{"x": 9000.0, "y": 8000.0}, {"x": 4000.0, "y": 8500.0}, {"x": 9500.0, "y": 4000.0},
                {"x": 3000.0, "y": 4000.0}, {"x": 6500.0, "y": 9500.0}],
    "vehicles": {"capacity": 2}, "subswarm_uavs": [8, 6, 6],
    "weights": {"alpha": 1.0, "beta": 1.0, "delta": 1000.0, "lambda_kill": 3000.0, "omega": 1.0},
    "router": {"population": 6, "generations": 3, "seed": 1},
    "adaptive": {"allocation": "consensus"},
    "comms": {"range_m": 20000.0, "loss": 0.1},
    "events": [{"kind": "lose_subswarm", "subswarm": 0, "at_s": 150.0}],
    "simulation": {"schedule": "warp", "duration_s": 1200.0, "formation": {"swarmHeight": 1}},
}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("consensus")
    write_small_terrain(tmp)
    (tmp / "mission.yaml").write_text(yaml.safe_dump(MISSION))
    return tmp


@pytest.fixture(scope="module")
def flight(files):
    bags = files / "bags"
    proc = subprocess.run(
        [sys.executable, "-m", "swarm_bringup.mission", str(files / "mission.yaml"), "--planners", "2",
         "--hosts", "2", "--terrain-config", str(files / "terrain.yaml"), "--bags", str(bags),
         "--log-dir", str(files / "logs"), "--timeout", "240", "--no-report", "--no-export",
         "--chaos", "1", "--chaos-faults", "router"],
        cwd=ROOT, capture_output=True, text=True, timeout=280)
    found = sorted(bags.glob("*_consensus_short")) if bags.exists() else []
    assert found, proc.stdout[-3000:] + proc.stderr[-3000:]
    return dict(proc=proc, bag=str(found[0]))


@pytest.fixture(scope="module")
def batch(files):
    os.chdir(ROOT)
    inputs = load_inputs(str(files / "mission.yaml"), terrain_file=str(files / "terrain.yaml"),
                         formation_overrides=MISSION["simulation"]["formation"])
    return fly(inputs, "consensus")


def test_the_mission_completes_with_the_router_killed_after_take_off(flight):
    proc = flight["proc"]
    assert proc.returncode in (0, 3), proc.stdout[-3000:] + proc.stderr[-3000:]
    with open(os.path.join(flight["bag"], "stages.json")) as handle:
        stages = json.load(handle)
    killed = [f for f in stages["chaos"]["injected"] if f["fault"] == "router"]
    assert killed and killed[0]["tick"] > 0                       # after take-off
    rec = Recording(flight["bag"])
    assert rec.revisions and all(killed[0]["tick"] < r.in_force_tick for r in rec.revisions)
    assert any("subswarm_gone" in r.cause for r in rec.revisions), [r.cause for r in rec.revisions]
    result = read_result(flight["bag"])
    assert result["uavs_lost_event"] == MISSION["subswarm_uavs"][0] and not result["aborted"]


def test_the_graph_decides_and_serves_as_the_batch_engines_consensus(flight, batch, files):
    rec = Recording(flight["bag"])
    assert [(int(r.in_force_tick), r.cause) for r in rec.revisions] == \
        [(r["tick"], r["cause"]) for r in batch.revisions]
    reached = sorted(int(t["target_id"]) for t in read_result(flight["bag"])["targets"] if t["reached"])
    assert reached == sorted(t for t, e in batch.targets.items() if e["served"])
    assert batch.consensus["information_violations"] == 0
    _, _, worst, compared, missing = graph_against_batch(flight["bag"], terrain_file=str(files / "terrain.yaml"))
    assert compared > 1000 and missing == 0
    assert worst == 0.0, f"graph and batch differ by {worst} m"
