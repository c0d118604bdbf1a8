"""The router buys triplets from two real planner processes and still finishes, with every
target in the plan once, when one planner is killed (SIGKILL) mid-run."""
import os
import textwrap

import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from swarm_processes import NodeProcess, in_ros_env, isolated_ros_env
from swarm_msgs.msg import MissionPlan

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
    cache_dir: {cache}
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
        procs.append(NodeProcess("path_planner", "planner", [
            "--ros-args", "--params-file", os.path.join(ROOT, "config/planner.yaml"), "-r", f"__node:=planner_{k}"] + extra,
            env=env, log_path=str(tmp_path / f"planner_{k}.log")))
    return procs


def start_router(tmp_path, env):
    return NodeProcess("router", "router", ["--ros-args", "-p", f"mission_file:={tmp_path / 'mission.yaml'}",
                                            "-p", f"cache_dir:={tmp_path / 'triplets'}", "-p", "min_planners:=2"],
                       env=env, log_path=str(tmp_path / "router.log"))


def test_plan_completes_when_a_planner_is_killed(tmp_path):
    env = isolated_ros_env()
    procs = start_pool(tmp_path, env)
    with in_ros_env(env):
        rclpy.init()
        node = rclpy.create_node("router_test")
        router = None
        try:
            for p in procs[1:]:
                assert p.wait_for_log("ready:", timeout=300), p.log_text()
            router = start_router(tmp_path, env)
            for _ in range(3000):                           # until planner_1 has solved a goal
                if "job " in procs[2].log_text() or not router.alive():
                    break
                rclpy.spin_once(node, timeout_sec=0.1)
            assert router.alive() and "job " in procs[2].log_text(), router.log_text()[-3000:]
            procs[2].kill()                                  # SIGKILL while the pool keeps it busy
            plans = []
            latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
            node.create_subscription(MissionPlan, "/mission/plan", plans.append, latched)
            for _ in range(3000):
                rclpy.spin_once(node, timeout_sec=0.1)
                if plans or not router.alive():
                    break
            assert plans, router.log_text()[-3000:]
            plan = plans[0]
            served = sorted(t for r in plan.routes for t in r.target_ids)
            assert served == list(range(6))
            assert all(len(r.target_ids) <= 3 for r in plan.routes) and len(plan.routes) <= 3   # the fleet
            assert all(len(r.waypoints) >= 3 and r.cost > 0 for r in plan.routes)
            assert abs(plan.routes[0].waypoints[0].position.x - 4000.0) < 750     # starts at the depot
            assert router.wait_for_log("plan published", 30.0)      # logged just after publishing
            log = router.log_text()
            assert "generation 3/3" in log
            assert "prefetched=" in log
            assert os.listdir(tmp_path / "triplets")                       # cache persisted
        finally:
            node.destroy_node()
            rclpy.try_shutdown()
            if router:
                router.stop()
            for p in procs:
                p.stop()


def test_the_router_refuses_a_pool_whose_planners_disagree(tmp_path):
    env = isolated_ros_env()
    procs = start_pool(tmp_path, env, ([], ["-p", "population:=40"]))
    try:
        for p in procs[1:]:
            assert p.wait_for_log("ready:", timeout=300), p.log_text()
        router = start_router(tmp_path, env)
        procs.append(router)
        assert router.proc.wait(timeout=120) == 2
        log = router.log_text()
        assert "the planners disagree on terrain or settings" in log and "planner_1" in log, log
        assert "Traceback" not in log
    finally:
        for p in procs:
            p.stop()
