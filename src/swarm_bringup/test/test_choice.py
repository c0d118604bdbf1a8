"""The take-off plan chosen for its odds (router.choose): the mission's file refuses a bad
choice; the candidates are flown on the mission's draws and the best kept, a tie going to the
mission's own weights; the mission the launcher gives the graph is the one the batch engine
flies."""
import pytest
import yaml

from router.mission import MissionError, load_mission, load_mission_doc
from swarm_bringup.adaptive import load_inputs
from swarm_bringup.choice import RISK_SCALES, chosen_doc

MISSION = {
    "name": "choice_short", "depot": {"x": 6000.0, "y": 5000.0},
    "targets": [{"x": 9000.0, "y": 8000.0}, {"x": 4000.0, "y": 8500.0}, {"x": 9500.0, "y": 4000.0}],
    "vehicles": {"capacity": 2}, "subswarm_uavs": [4, 4],
    "weights": {"alpha": 1.0, "beta": 1.0, "delta": 1000.0, "lambda_kill": 3000.0, "omega": 1.0},
    "router": {"population": 6, "generations": 3, "seed": 1, "choose": "expected_value", "choose_draws": 2},
    "adaptive": {"attrition": True},
    "simulation": {"schedule": "warp", "duration_s": 1200.0, "formation": {"swarmHeight": 1}},
}




@pytest.mark.parametrize("router, named", [
    ({"choose": "best"}, "router.choose: expected one of cost, expected_value, quantile"),
    ({"choose": "quantile", "choose_quantile": 1.5}, r"router.choose_quantile: expected a number in \(0, 1\)"),
    ({"choose_draws": 0}, "router.choose_draws: expected an integer >= 1"),
])
def test_a_bad_choice_is_refused_with_the_field_named(tmp_path, router, named):
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(dict(MISSION, router=router)))
    with pytest.raises(MissionError, match=named):
        load_mission(str(tmp_path / "m.yaml"))


def test_the_candidates_are_flown_and_a_tie_keeps_the_missions_own_weights(tmp_path, terrain):
    # no threat on this terrain: every candidate plans the same routes and serves the same
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(MISSION))
    inputs = load_inputs(str(tmp_path / "m.yaml"), terrain, formation_overrides={"swarmHeight": 1})
    choice = inputs.choice
    assert [c["scale"] for c in choice["candidates"]] == list(RISK_SCALES)
    assert all(c["draws"] == 2 for c in choice["candidates"])
    assert len({c["score"] for c in choice["candidates"]}) == 1 and choice["chosen_scale"] == 1.0
    assert inputs.mission.router.choose == "cost" and inputs.take_off is not None


def test_a_lethal_threat_makes_the_choice_and_the_graphs_mission_is_the_batch_ones(tmp_path, terrain):
    doc = dict(MISSION, threats=[dict(name="sam", x=7500.0, y=6500.0, antenna_height=10.0, detect_radius=4000.0,
                                      kill_radius=2000.0, lethality=0.9)])
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(doc))
    inputs = load_inputs(str(tmp_path / "m.yaml"), terrain, formation_overrides={"swarmHeight": 1})
    again = load_inputs(str(tmp_path / "m.yaml"), terrain, formation_overrides={"swarmHeight": 1})
    assert inputs.choice == again.choice                      # seeded: the same choice every time
    best = max(c["score"] for c in inputs.choice["candidates"])
    chosen = next(c for c in inputs.choice["candidates"] if c["scale"] == inputs.choice["chosen_scale"])
    assert chosen["score"] == best
    # what the launcher writes for the graph: the chosen weights, the choice made
    (tmp_path / "chosen.yaml").write_text(yaml.safe_dump(chosen_doc(load_mission_doc(str(tmp_path / "m.yaml")),
                                                                    inputs.mission)))
    given = load_mission(str(tmp_path / "chosen.yaml"))
    assert given.weights == inputs.mission.weights and given.router.choose == "cost"
    scale = inputs.choice["chosen_scale"]
    assert given.weights.lambda_kill == pytest.approx(MISSION["weights"]["lambda_kill"] * scale)
