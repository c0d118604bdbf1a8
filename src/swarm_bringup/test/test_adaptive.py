"""The adaptive mission in the batch engine, on the default mission with spare capacity
(vehicles.capacity 5: the router flies 3 sub-swarms) and sub-swarm 1 lost at 240 s: the
adaptive swarm serves what the survivors' capacity allows and names the rest as dropped for
capacity, the frozen plan loses the lost sub-swarm's targets, and bad input is refused
before take-off with the entry named."""
import os

import numpy as np
import pytest
import yaml

from router.mission import MissionError
from swarm_bringup.adaptive import conflicts_in_force, fly, killzone_steps, load_inputs
from terrain_server.grid import Grid
from terrain_server.layers import LayerParams, Layers
from terrain_server.threats import Threat

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))


def mission_file(tmp_path, **changes):
    with open(os.path.join(ROOT, "config", "missions", "default.yaml")) as handle:
        doc = yaml.safe_load(handle)
    doc["vehicles"]["capacity"] = 5
    doc["events"] = [{"kind": "lose_subswarm", "subswarm": 1, "at_s": 240.0}]
    for key, value in changes.items():
        doc[key] = value
    path = tmp_path / "adaptive.yaml"
    path.write_text(yaml.safe_dump(doc))
    return str(path), doc["simulation"]["formation"]


@pytest.fixture(scope="module")
def flights(tmp_path_factory):
    os.chdir(ROOT)
    path, formation = mission_file(tmp_path_factory.mktemp("adaptive"))
    inputs = load_inputs(path, formation_overrides=formation)
    return {p: fly(inputs, p) for p in ("adaptive", "frozen", "consensus")}


def test_the_survivors_take_over_what_their_capacity_allows(flights):
    adaptive, frozen = flights["adaptive"], flights["frozen"]
    assert adaptive.lost == frozen.lost == {"scripted": 20}
    lost_targets = [t for t, e in frozen.targets.items() if not e["served"]]
    assert lost_targets, "the frozen plan should lose the lost sub-swarm's targets"
    served = sum(e["served"] for e in adaptive.targets.values())
    assert served > 12 - len(lost_targets)
    revision = adaptive.revisions[0]
    assert revision["tick"] == 480 and revision["cause"] == "subswarm_gone"
    spare = 2 * 5 - sum(1 for e in adaptive.targets.values() if e["served"] and e["subswarm"] in (0, 2))
    assert spare >= 0
    for t, e in adaptive.targets.items():
        if not e["served"]:
            assert e["reason"] == "capacity", (t, e)


def test_the_leads_take_over_the_lost_subswarms_targets_by_consensus_from_what_they_know(flights):
    consensus, frozen = flights["consensus"], flights["frozen"]
    assert consensus.lost == {"scripted": 20}
    assert consensus.value_served > frozen.value_served           # the lost sub-swarm's targets taken over
    first = consensus.revisions[0]
    assert first["cause"] == "subswarm_gone" and first["tick"] > 480   # told by its silence, not by the world
    record = consensus.consensus
    assert record["information_violations"] == 0 and record["auction_conflicts"] == 0 and all(record["settled"])
    assert conflicts_in_force(consensus) == []
    def by_survivors(flight):
        return sum(1 for e in flight.targets.values() if e["served"] and e["subswarm"] in (0, 2))
    assert by_survivors(consensus) > by_survivors(frozen)


@pytest.mark.parametrize("changes, message", [
    (dict(targets=[{"x": 30000.0, "y": 30000.0}, {"x": 500000.0, "y": 30000.0, "hidden": True}]),
     r"targets\[1\]: \(500000, 30000\) m is outside the map"),
    (dict(vehicles={"capacity": 5, "endurance_s": 100.0}), "vehicles.endurance_s 100 s"),
])
def test_bad_adaptive_missions_are_refused_before_take_off(tmp_path, changes, message):
    os.chdir(ROOT)
    path, formation = mission_file(tmp_path, **changes)
    with pytest.raises(MissionError, match=message):
        fly(load_inputs(path, formation_overrides=formation), "adaptive")


def test_kill_zone_steps_count_a_swarm_caught_inside_apart_until_it_is_out():
    grid = Grid(100, 100, 100.0, -5000.0, -5000.0)
    zeros = np.zeros((grid.rows, grid.cols), np.float32)
    threat = Threat("popup", 0.0, 0.0, 10.0, 3000.0, 1000.0, 0.5, hidden=True)
    layers = Layers(grid, [threat], LayerParams(), "", zeros, zeros, zeros, zeros, zeros, zeros[None])
    ticks = np.arange(10)
    # UAV 0 is inside at the revision (tick 0), flies out by tick 4 and back in at ticks 8, 9;
    # UAV 1 flies in from outside at ticks 6 and 7
    x0 = [500.0, 700.0, 900.0, 1100.0, 1400.0, 1600.0, 1500.0, 1300.0, 800.0, 600.0]
    x1 = [3000.0, 2500.0, 2000.0, 1800.0, 1600.0, 1300.0, 900.0, 700.0, 1500.0, 2000.0]
    position = np.zeros((10, 2, 2))
    position[:, 0, 0], position[:, 1, 1] = x0, x1
    alive = np.ones((10, 2), dtype=bool)
    far = np.array([[4000.0, 4000.0]])
    # the reach beyond the ring is 300 m: UAV 0 is out at tick 4 (1400 m)
    avoid, unavoidable, escaping = killzone_steps([(0, 0)], [0], layers, ticks, position, alive, far, 300.0)
    assert (avoid, unavoidable, escaping) == (4, 0, 2)     # ticks 1, 2 escaping; 6, 7 and 8, 9 avoidable
    assert killzone_steps([(0, 0)], [0], layers, ticks, position, alive, np.array([[0.0, 900.0]]), 300.0) == (0, 4, 2)
