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
])
def test_bad_missions_name_the_field(tmp_path, change, message):
    path = tmp_path / "m.yaml"
    path.write_text(GOOD.replace(*change))
    with pytest.raises(MissionError, match=message):
        load_mission(path)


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
