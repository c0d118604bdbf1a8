"""Faults during planning. A planner killed (SIGKILL) while it solves: the router
re-dispatches its goal to the other planner and the final plan equals the plan of a
fault-free run with the same seeds (no triplet lost, none solved differently). The terrain
server killed and restarted mid-plan: it loads its layers from its cache, and the planners
and the router carry on to the same plan."""
import os
import textwrap
import time

import pytest
import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from swarm_contracts import names
from swarm_contracts.qos import ANNOUNCE_QOS
from swarm_contracts.status import READY, StatusBoard
from swarm_msgs.msg import MissionPlan, PlannerAnnounce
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
    layer_cache_dir: {cache}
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
    procs = [NodeProcess(names.TERRAIN_SERVER, names.TERRAIN_SERVER, ["--ros-args", "--params-file", str(tmp / "terrain.yaml")],
                         env=env, log_path=str(tmp / "terrain.log"))]
    planners = [names.planner_name(k) for k in range(2)]
    for name in planners:
        procs.append(NodeProcess("path_planner", names.PLANNER, [
            "--ros-args", "--params-file", os.path.join(ROOT, "config/planner.yaml"), "-r", f"__node:={name}"],
            env=planner_env, log_path=str(tmp / f"{name}.log"), wrapper=planner_wrapper))
    with in_ros_env(probe_env):
        rclpy.init()
        node = rclpy.create_node("fault_test")
        board = StatusBoard(node)
        announced = {}                  # planner -> its latest PlannerAnnounce (jobs done)
        node.create_subscription(PlannerAnnounce, names.ANNOUNCE, lambda m: announced.__setitem__(m.name, m),
                                 ANNOUNCE_QOS)
        try:
            for name, p in zip(planners, procs[1:]):
                board.wait_for(name, READY, 300.0, proc=p)
            router = NodeProcess(names.ROUTER, names.ROUTER, [
                "--ros-args", "-p", f"mission_file:={tmp / 'mission.yaml'}",
                "-p", f"triplet_cache_dir:={tmp / 'triplets'}", "-p", "min_planners:=2"],
                env=env, log_path=str(tmp / "router.log"))
            procs.append(router)
            if restart_terrain:
                procs[0].kill()
                # the new server's ready event, not the killed one's (its history is gone with it)
                board.events.pop((names.TERRAIN_SERVER, READY), None)
                procs[0] = NodeProcess(names.TERRAIN_SERVER, names.TERRAIN_SERVER, [
                    "--ros-args", "--params-file", str(tmp / "terrain.yaml")], env=env,
                    log_path=str(tmp / "terrain_restarted.log"))
                ready = board.wait_for(names.TERRAIN_SERVER, READY, 120.0, proc=procs[0], pid=procs[0].pid)
                assert ready["layers_from_cache"], ready
            if kill_after_first_job:
                # on the planner's own progress: its first job solved (it says so on the announce topic)
                deadline = time.monotonic() + 150.0
                while (announced.get(planners[1]) is None or announced[planners[1]].jobs_done < 1) \
                        and router.alive() and time.monotonic() < deadline:
                    rclpy.spin_once(node, timeout_sec=0.05)
                assert announced.get(planners[1]) and announced[planners[1]].jobs_done >= 1, router.log_text()[-2000:]
                procs[2].kill()                     # SIGKILL while the pool keeps it busy
            plans = []
            latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
            node.create_subscription(MissionPlan, names.PLAN, plans.append, latched)
            # the router says it is ready once the plan is published, with the pool's figures
            ready = board.wait_for(names.ROUTER, READY, 300.0, proc=router)
            deadline = time.monotonic() + 30.0
            while not plans and time.monotonic() < deadline:
                rclpy.spin_once(node, timeout_sec=0.05)
            assert plans, router.log_text()[-3000:]
            return plans[0], ready, router.log_text()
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
    faulty, ready, _ = plan_once(tmp_path / "fault", kill_after_first_job=True)
    assert ready["pool"]["redispatched"] >= 1, ready     # the killed planner's goal went to the other
    assert routes_of(faulty) == routes_of(clean)
    assert abs(faulty.total_cost - clean.total_cost) < 1e-6
    served = sorted(t for r in faulty.routes for t in r.target_ids)
    assert served == list(range(6))                 # zero lost triplets: every target planned
    assert all(len(r.target_ids) <= 3 for r in faulty.routes) and len(faulty.routes) <= 3   # the fleet
    assert all(len(r.waypoints) >= 3 and r.cost > 0 for r in faulty.routes)
    assert abs(faulty.routes[0].waypoints[0].position.x - 4000.0) < 750     # starts at the depot
    assert faulty.generations == 3 and ready["pool"]["solved"] > 0
    assert os.listdir(tmp_path / "fault" / "triplets")                      # cache persisted


def test_terrain_server_restarted_mid_plan(tmp_path, clean):
    (tmp_path / "restart").mkdir()
    restarted = plan_once(tmp_path / "restart", restart_terrain=True)[0]
    assert routes_of(restarted) == routes_of(clean)
