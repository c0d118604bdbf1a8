"""Faults during planning. A planner killed (SIGKILL) while it solves: the router
re-dispatches its goal to the other planner and the final plan equals the plan of a
fault-free run with the same seeds (no triplet lost, none solved differently). The terrain
server killed and restarted mid-plan: it loads its layers from its cache, and the planners
and the router carry on to the same plan."""
import os
import textwrap

import pytest
import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from swarm_msgs.msg import MissionPlan
from swarm_processes import NodeProcess, crash_safe_env, in_ros_env, isolated_ros_env

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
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
name: faults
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


def plan_once(tmp, kill_after_first_job=False, restart_terrain=False, env_local=None,
              env_remote=None, planner_wrapper=()):
    """One planning run; env_local / env_remote adapt the environment of the nodes in this
    namespace and of the planners (run through planner_wrapper, e.g. another netns)."""
    base = isolated_ros_env()
    probe_env = env_local(base) if env_local else base
    # processes are SIGKILLed in the fault runs: those run with no shared memory
    env = crash_safe_env(probe_env, ROOT) if kill_after_first_job or restart_terrain else probe_env
    planner_env = env_remote(base) if env_remote else env
    (tmp / "terrain.yaml").write_text(textwrap.dedent(TERRAIN.format(cache=tmp / "cache")))
    (tmp / "mission.yaml").write_text(textwrap.dedent(MISSION))
    procs = [NodeProcess("terrain_server", "terrain_server", ["--ros-args", "--params-file", str(tmp / "terrain.yaml")],
                         env=env, log_path=str(tmp / "terrain.log"))]
    for k in range(2):
        procs.append(NodeProcess("path_planner", "planner", [
            "--ros-args", "--params-file", os.path.join(ROOT, "config/planner.yaml"), "-r", f"__node:=planner_{k}"],
            env=planner_env, log_path=str(tmp / f"planner_{k}.log"), wrapper=planner_wrapper))
    with in_ros_env(probe_env):
        rclpy.init()
        node = rclpy.create_node("fault_test")
        try:
            for p in procs[1:]:
                assert p.wait_for_log("ready:", timeout=300), p.log_text()
            router = NodeProcess("router", "router", [
                "--ros-args", "-p", f"mission_file:={tmp / 'mission.yaml'}",
                "-p", f"cache_dir:={tmp / 'triplets'}", "-p", "min_planners:=2"],
                env=env, log_path=str(tmp / "router.log"))
            procs.append(router)
            if restart_terrain:
                procs[0].kill()
                procs[0] = NodeProcess("terrain_server", "terrain_server", [
                    "--ros-args", "--params-file", str(tmp / "terrain.yaml")], env=env,
                    log_path=str(tmp / "terrain_restarted.log"))
                assert procs[0].wait_for_log("ready: serving", 120.0), procs[0].log_text()
                assert "layers loaded from cache" in procs[0].log_text()
            if kill_after_first_job:
                for _ in range(3000):
                    if "job " in procs[2].log_text() or not router.alive():
                        break
                    rclpy.spin_once(node, timeout_sec=0.05)
                assert "job " in procs[2].log_text(), router.log_text()[-2000:]
                procs[2].kill()                     # SIGKILL while the pool keeps it busy
            plans = []
            latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
            node.create_subscription(MissionPlan, "/mission/plan", plans.append, latched)
            for _ in range(6000):
                rclpy.spin_once(node, timeout_sec=0.05)
                if plans or not router.alive():
                    break
            assert plans, router.log_text()[-3000:]
            router.wait_for_log("plan published", 30.0)     # logged just after publishing, with the pool's stats
            return plans[0], router.log_text()
        finally:
            node.destroy_node()
            rclpy.try_shutdown()
            for p in procs:
                p.stop()


def routes_of(plan):
    return [(list(r.target_ids), [(round(w.position.x, 6), round(w.position.y, 6)) for w in r.waypoints],
             round(r.cost, 6)) for r in plan.routes]


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    return plan_once(tmp_path_factory.mktemp("clean"))[0]


def test_killed_planner_changes_nothing_in_the_plan(tmp_path, clean):
    (tmp_path / "fault").mkdir()
    faulty, log = plan_once(tmp_path / "fault", kill_after_first_job=True)
    assert "re-dispatch" in log or "redispatched=" in log
    assert routes_of(faulty) == routes_of(clean)
    assert abs(faulty.total_cost - clean.total_cost) < 1e-6
    served = sorted(t for r in faulty.routes for t in r.target_ids)
    assert served == list(range(6))                 # zero lost triplets: every target planned
    assert all(len(r.target_ids) <= 3 for r in faulty.routes) and len(faulty.routes) <= 3   # the fleet
    assert all(len(r.waypoints) >= 3 and r.cost > 0 for r in faulty.routes)
    assert abs(faulty.routes[0].waypoints[0].position.x - 4000.0) < 750     # starts at the depot
    assert "generation 3/3" in log and "prefetched=" in log
    assert os.listdir(tmp_path / "fault" / "triplets")                      # cache persisted


def test_terrain_server_restarted_mid_plan(tmp_path, clean):
    (tmp_path / "restart").mkdir()
    restarted, _ = plan_once(tmp_path / "restart", restart_terrain=True)
    assert routes_of(restarted) == routes_of(clean)
