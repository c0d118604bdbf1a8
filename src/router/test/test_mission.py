"""Mission files: the default one loads; bad ones name the field at fault."""
import pathlib

import pytest

from router.mission import MissionError, load_mission

DEFAULT = pathlib.Path(__file__).resolve().parents[3] / "config" / "missions" / "default.yaml"
GOOD = """name: m
depot: {x: 0.0, y: 0.0}
targets:
  - {x: 1000.0, y: 1000.0, demand: 1}
vehicles: {capacity: 2}
subswarm_uavs: [10]
"""


def test_the_default_mission_loads():
    m = load_mission(DEFAULT)
    assert len(m.targets) == 12 and m.capacity == 3 and m.points.shape == (13, 2)
    assert m.demand[0] == 0 and sum(m.subswarm_uavs) == 80


@pytest.mark.parametrize("change, message", [
    (("vehicles: {capacity: 2}", "vehicles: {capacity: 0}"), "vehicles.capacity"),
    (("demand: 1", "demand: 5"), "exceeds vehicles.capacity"),
    (("x: 1000.0", "x: east"), r"targets\[0\].x"),
    (("subswarm_uavs: [10]", "subswarm_uavs: []"), "subswarm_uavs"),
    (("name: m\n", ""), "missing 'name'"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\nweights: {gamma: 1.0}"), "weights.gamma: unknown"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\ntime_on_target: {targets: [3]}"), r"time_on_target.targets"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\ntime_on_target: {targets: [0], at: soon}"), r"time_on_target.at"),
    (("demand: 1}", "demand: 2}\n  - {x: 9.0, y: 9.0}"), "the targets. demand 3 exceeds what 1 sub-swarms"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\ntarget_radius_m: -5"), "target_radius_m"),
    (("demand: 1}", "demand: 1, value: 0}"), r"targets\[0\].value: must be > 0"),
    (("demand: 1}", "demand: 1, hidden: 1}"), r"targets\[0\].hidden: expected true or false"),
    (("demand: 1}", "demand: 1, hidden: true}"), "every target is hidden"),
    (("demand: 1}", "demand: 1, colour: red}"), r"targets\[0\].colour: unknown field"),
    (("vehicles: {capacity: 2}", "vehicles: {capacity: 2, endurance_s: -1}"), "vehicles.endurance_s"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\nevents: [{kind: explode, at_s: 5}]"),
     r"events\[0\].kind: unknown kind 'explode'"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\nevents: [{kind: lose_subswarm, subswarm: 0, at_s: 5000}]"),
     r"events\[0\].at_s: 5000 s is not within the mission's duration \(0, 3600\) s"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\nevents: [{kind: lose_subswarm, subswarm: 3, at_s: 50}]"),
     r"events\[0\].subswarm"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\nevents: [{kind: lose_uavs, uavs: [10], at_s: 50}]"),
     r"events\[0\].uavs"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\nevents: [{kind: lose_uavs, uavs: [1], at_s: 5, after_target: 0}]"),
     "exactly one of at_s"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\nadaptive: {attrition: 1}"), "adaptive.attrition"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\nadaptive: {radar: 1}"), "adaptive.radar: unknown setting"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\nrouter: {triplets: swarm}"),
     "router.triplets: expected one of formation, single_vehicle, got 'swarm'"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\nrouter: {speed: 3}"), "router.speed: unknown setting"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\nsearch_areas: [{x: 1.0, y: 2.0, radius_m: 2000}]"),
     r"search_areas\[0\].radius_m: expected metres in \[0, adaptive.sensor_range_m 2000\), got 2000"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\nsearch_areas: [{x: 1.0, y: 2.0, size: 3}]"),
     r"search_areas\[0\].size: unknown field"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\nsearch_areas: [{x: 1.0}]"), r"search_areas\[0\]"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\nsearch_areas: {x: 1.0, y: 2.0}"), "search_areas: expected a list"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10, 8]\ncomms: {range_m: -5}"), r"comms.range_m: expected metres > 0, got -5"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10, 8]\ncomms: {loss: 1.0}"), r"comms.loss: expected a probability in \[0, 1\)"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10, 8]\ncomms: {loss: lots}"), "comms.loss: expected a number, got 'lots'"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10, 8]\ncomms: {relay: 1}"), "comms.relay: expected true or false"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10, 8]\ncomms: {power_w: 5}"), "comms.power_w: unknown setting"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10]\nadaptive: {allocation: consensus}"),
     "adaptive.allocation: consensus needs at least 2 sub-swarms to agree, subswarm_uavs has 1"),
    (("subswarm_uavs: [10]", "subswarm_uavs: [10, 8]\nadaptive: {allocation: vote}"),
     "adaptive.allocation: expected one of central, consensus, got 'vote'"),
])
def test_bad_missions_name_the_field(tmp_path, change, message):
    path = tmp_path / "m.yaml"
    path.write_text(GOOD.replace(*change))
    with pytest.raises(MissionError, match=message):
        load_mission(path)


def test_a_missions_triplets_are_costed_for_its_formation_unless_it_says_single_vehicle(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text(GOOD)
    assert load_mission(path).router.triplets == "formation"
    path.write_text(GOOD + "router: {triplets: single_vehicle}\n")
    assert load_mission(path).router.triplets == "single_vehicle"


def test_time_on_target_loads(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text(GOOD + "time_on_target: {targets: [0], at: 600}\n")
    m = load_mission(path)
    assert m.tot_targets == (0,) and m.tot_time_s == 600.0 and m.target_radius_m == 150.0


def test_unreadable_mission_files(tmp_path):
    with pytest.raises(MissionError, match="No such file"):
        load_mission(tmp_path / "none.yaml")
    (tmp_path / "bad.yaml").write_text("name: [unclosed")
    with pytest.raises(MissionError, match="not valid YAML"):
        load_mission(tmp_path / "bad.yaml")


def test_the_router_node_stops_with_status_2_on_a_bad_mission(tmp_path):
    from swarm_processes import NodeProcess, isolated_ros_env
    path = tmp_path / "m.yaml"
    path.write_text(GOOD.replace("vehicles: {capacity: 2}", "vehicles: {capacity: -1}"))
    router = NodeProcess("router", "router", ["--ros-args", "-p", f"mission_file:={path}"],
                         env=isolated_ros_env(), log_path=str(tmp_path / "router.log"))
    try:
        router.proc.wait(timeout=120)
    finally:
        code = router.stop()
    log = router.log_text()
    assert code == 2 and "vehicles.capacity" in log and "Traceback" not in log


def test_an_adaptive_mission_loads(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text(GOOD.replace("demand: 1}", "demand: 1, value: 2.5}\n  - {x: 3000.0, y: 0.0, hidden: true}")
                    + "adaptive: {attrition: true, sensor_range_m: 900}\n"
                    + "events: [{kind: lose_subswarm, subswarm: 0, after_target: 1}, {kind: lose_uavs, uavs: [3, 1], at_s: 60}]\n"
                    + "threats: [{name: popup, x: 1.0, y: 2.0, antenna_height: 5, detect_radius: 900, kill_radius: 300,"
                    + " lethality: 0.5, hidden: true}]\n")
    m = load_mission(path)
    assert m.value.tolist() == [2.5, 1.0] and m.hidden.tolist() == [False, True]
    assert m.adaptive.attrition and m.adaptive.sensor_range_m == 900.0 and m.adaptive.replan
    assert [e.kind for e in m.events] == ["lose_subswarm", "lose_uavs"] and m.events[1].uavs == (1, 3)
    assert m.hidden_threats == ("popup",) and m.threats[0]["hidden"] is True
    assert m.search_areas.shape == (0, 3) and "search_areas" not in m.in_flight_features()


def test_a_comms_section_loads_seeded_by_the_missions_seed_unless_it_gives_one(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text(GOOD.replace("[10]", "[10, 8]") + "adaptive: {allocation: consensus, seed: 7}\n"
                    + "comms: {range_m: 12000, loss: 0.1, delay_s: 1.0, relay: false}\n")
    m = load_mission(path)
    assert m.adaptive.allocation == "consensus"
    assert (m.comms.range_m, m.comms.loss, m.comms.delay_s, m.comms.relay, m.comms.seed) == (12000, 0.1, 1.0, False, 7)
    assert m.comms.line_of_sight and m.comms.hop_rounds == 2
    assert load_mission(DEFAULT).comms.seed == 1 and load_mission(DEFAULT).adaptive.allocation == "central"


def test_search_areas_load_and_are_not_part_of_the_take_off_mission(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text(GOOD.replace("demand: 1}", "demand: 1}\n  - {x: 3000.0, y: 0.0, hidden: true}")
                    + "adaptive: {sensor_range_m: 900}\n"
                    + "search_areas: [{x: 2800.0, y: 100.0, radius_m: 500}, {x: -50.0, y: 40.0}]\n")
    m = load_mission(path)
    assert m.search_areas.tolist() == [[2800.0, 100.0, 500.0], [-50.0, 40.0, 0.0]]
    assert "search_areas" in m.in_flight_features()
    visible, _ = m.take_off()
    assert visible.search_areas.shape == (0, 3)


def test_weights_the_mission_leaves_out_take_the_one_default_in_the_node_and_offline(tmp_path):
    """One rule for missing weights: the router node's goals (router.goals) and router.offline
    (which plans with mission.weights itself) optimise the same objective."""
    from dataclasses import asdict

    from path_planner.problem import Weights
    from router.goals import triplet_goal
    path = tmp_path / "m.yaml"
    path.write_text(GOOD + "weights: {delta: 500.0}\n")
    m = load_mission(path)
    assert m.weights == Weights(delta=500.0) and m.weights.alpha == Weights().alpha > 0
    goal = triplet_goal((0, 0), (1000, 1000), (0, 0), m.weights, 1, (0, 1, 0))
    assert {k: getattr(goal, k) for k in asdict(m.weights)} == asdict(m.weights)
    path.write_text(GOOD)
    assert load_mission(path).weights == Weights()
    path.write_text(GOOD + "weights: {alpha: 0, beta: 0, delta: 0, lambda_kill: 0, omega: 0}\n")
    with pytest.raises(MissionError, match="at least one weight must be > 0"):
        load_mission(path)
