"""The adaptive mission in the batch engine, on the default mission with spare capacity
(vehicles.capacity 5: the router flies 3 sub-swarms) and sub-swarm 1 lost at 240 s: the
adaptive swarm serves what the survivors' capacity allows and names the rest as dropped for
capacity, the frozen plan loses the lost sub-swarm's targets, and bad input is refused
before take-off with the entry named."""
import os

import pytest
import yaml

from router.mission import MissionError
from swarm_bringup.adaptive import fly, load_inputs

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
    return {p: fly(inputs, p) for p in ("adaptive", "frozen")}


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
