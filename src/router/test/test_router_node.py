"""The router node with real planner processes: a pool whose planners disagree is refused.
(A planner killed mid-plan, with the plan checked against a fault-free one, is
test/faults/test_planner_killed.py.)"""
import os
import textwrap

from swarm_contracts import names
from swarm_contracts.exits import EXIT_BAD_INPUT
from swarm_processes import NodeProcess, isolated_ros_env, wait_ready

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
TERRAIN = """
terrain_server:
  ros__parameters:
    terrain_source: synthetic
    cell_size: 750.0
    synthetic_rows: 60
    synthetic_cols: 60
    synthetic_seed: 5
    threats_file: ""
    hideability_radius: 3000.0
    layer_cache_dir: {cache}
"""
MISSION = """
name: test
depot: {x: 4000.0, y: 4000.0}
targets:
  - {x: 12000.0, y: 30000.0}
  - {x: 25000.0, y: 38000.0}
  - {x: 40000.0, y: 30000.0}
  - {x: 38000.0, y: 12000.0}
  - {x: 20000.0, y: 16000.0}
  - {x: 30000.0, y: 24000.0}
vehicles: {capacity: 3}
subswarm_uavs: [10, 10, 10]
router: {population: 6, generations: 3, seed: 2}
"""


def start_pool(tmp_path, env, planner_extras=([], [])):
    """The terrain server and one planner per entry of planner_extras (extra arguments),
    with the mission file written: the processes, terrain server first."""
    (tmp_path / "terrain.yaml").write_text(textwrap.dedent(TERRAIN.format(cache=tmp_path / "cache")))
    (tmp_path / "mission.yaml").write_text(textwrap.dedent(MISSION))
    procs = [NodeProcess("terrain_server", "terrain_server", ["--ros-args", "--params-file", str(tmp_path / "terrain.yaml")],
                         env=env, log_path=str(tmp_path / "terrain.log"))]
    for k, extra in enumerate(planner_extras):
        procs.append(NodeProcess("path_planner", names.PLANNER, [
            "--ros-args", "--params-file", os.path.join(ROOT, "config/planner.yaml"),
            "-r", f"__node:={names.planner_name(k)}"] + extra,
            env=env, log_path=str(tmp_path / f"planner_{k}.log")))
    return procs


def start_router(tmp_path, env):
    return NodeProcess("router", "router", ["--ros-args", "-p", f"mission_file:={tmp_path / 'mission.yaml'}",
                                            "-p", f"triplet_cache_dir:={tmp_path / 'triplets'}", "-p", "min_planners:=2"],
                       env=env, log_path=str(tmp_path / "router.log"))


def test_the_router_refuses_a_pool_whose_planners_disagree(tmp_path):
    env = isolated_ros_env()
    procs = start_pool(tmp_path, env, ([], ["-p", "population:=40"]))
    try:
        wait_ready(env, {names.planner_name(k): p for k, p in enumerate(procs[1:])}, 300.0)
        router = start_router(tmp_path, env)
        procs.append(router)
        assert router.proc.wait(timeout=120) == EXIT_BAD_INPUT
        log = router.log_text()
        assert "the planners disagree on terrain or settings" in log and "planner_1" in log, log
        assert "Traceback" not in log
    finally:
        for p in procs:
            p.stop()
