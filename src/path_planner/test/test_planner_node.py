"""The planner node answers real PlanTriplet goals over rclpy, in its own process and domain."""
import os
import textwrap
import time

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import Point
from rclpy.action import ActionClient
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from swarm_contracts import names
from swarm_contracts.status import READY, StatusBoard
from swarm_msgs.action import PlanTriplet, PlanTriplets
from swarm_msgs.msg import PlannerAnnounce, TripletJob, TripletSolution
from swarm_processes import NodeProcess, in_ros_env, isolated_ros_env

PLANNER = names.planner_name(7)
TERRAIN = """
terrain_server:
  ros__parameters:
    terrain_source: synthetic
    cell_size: 750.0
    synthetic_rows: 60
    synthetic_cols: 60
    synthetic_seed: 3
    threats_file: {threats}
    hideability_radius: 3000.0
    layer_cache_dir: {cache}
"""

# a pop-up threat: in no layer the terrain server serves, known to a goal that names it revealed
POPUP = """threats:
  - {name: popup, x: 22000.0, y: 22000.0, antenna_height: 10.0, detect_radius: 8000.0, kill_radius: 4000.0,
     lethality: 1.0, hidden: true}
"""


@pytest.fixture(scope="module")
def graph(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("planner_node")
    env = isolated_ros_env()
    (tmp / "threats.yaml").write_text(POPUP)
    (tmp / "terrain.yaml").write_text(textwrap.dedent(TERRAIN.format(cache=tmp / "cache", threats=tmp / "threats.yaml")))
    repo = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
    procs = [NodeProcess("terrain_server", "terrain_server", ["--ros-args", "--params-file", str(tmp / "terrain.yaml")],
                         env=env, log_path=str(tmp / "terrain.log"))]
    procs.append(NodeProcess("path_planner", "planner",
                             ["--ros-args", "--params-file", os.path.join(repo, "config/planner.yaml"),
                              "-r", f"__node:={PLANNER}"], env=env, log_path=str(tmp / "planner.log")))
    with in_ros_env(env):
        rclpy.init()
        node = rclpy.create_node("planner_test_client")
        try:
            StatusBoard(node).wait_for(PLANNER, READY, 240.0, proc=procs[1])
            yield node, procs
        finally:
            node.destroy_node()
            rclpy.try_shutdown()
            codes = [p.stop() for p in procs]
    assert codes == [0, 0], [p.log_text()[-2000:] for p in procs]


def send(node, goal, timeout=120.0, cancel_after=None, action=PlanTriplet, name=names.PLAN_TRIPLET):
    client = ActionClient(node, action, names.planner_action(PLANNER, name))
    assert client.wait_for_server(timeout_sec=30)
    feedback = []
    future = client.send_goal_async(goal, feedback_callback=lambda f: feedback.append(f.feedback))
    rclpy.spin_until_future_complete(node, future, timeout_sec=timeout)
    handle = future.result()
    assert handle.accepted
    if cancel_after is not None:
        deadline = time.monotonic() + timeout
        while len(feedback) < cancel_after and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
        rclpy.spin_until_future_complete(node, handle.cancel_goal_async(), timeout_sec=timeout)
    result_future = handle.get_result_async()
    rclpy.spin_until_future_complete(node, result_future, timeout_sec=timeout)
    # feedback and result travel on different topics: the result may overtake the last
    # feedback messages, and rclpy's client drops feedback of a goal it has the result of
    client.destroy()
    return result_future.result(), feedback


def goal(start, mid, end, **fields):
    return PlanTriplet.Goal(start=Point(x=start[0], y=start[1]), mid=Point(x=mid[0], y=mid[1]),
                            end=Point(x=end[0], y=end[1]), seed=3, job_id="t1", **fields)


def test_a_goal_is_solved_with_feedback_and_the_planner_announces_itself(graph):
    node, procs = graph
    announced = []
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_subscription(PlannerAnnounce, names.ANNOUNCE, announced.append, latched)
    for _ in range(100):
        rclpy.spin_once(node, timeout_sec=0.1)
        if announced:
            break
    assert announced and announced[-1].action_name == names.planner_action(PLANNER, names.PLAN_TRIPLET)
    assert announced[-1].batch_action_name == names.planner_action(PLANNER, names.PLAN_TRIPLETS)
    assert announced[-1].state == PlannerAnnounce.STATE_IDLE

    response, feedback = send(node, goal((3000.0, 4000.0), (25000.0, 40000.0), (42000.0, 8000.0)))
    result = response.result
    assert result.success, result.message
    assert result.job_id == "t1" and result.planner_name == PLANNER
    assert len(result.waypoints) >= 3 and 0 < result.mid_index < len(result.waypoints) - 1
    assert abs(result.waypoints[result.mid_index].x - 25000.0) < 750 and len(result.pareto) >= 1
    assert 0 < result.half_cost < result.full_cost and 0 <= result.half_risk <= result.risk
    # period 1: a feedback every generation. A reader that falls behind keeps only the last 10
    # (the action's feedback QoS, KEEP_LAST 10): on a loaded machine the test saw 41..50 only,
    # or gaps. Progress in order, and consecutive generations wherever none was lost.
    generations = [f.generation for f in feedback]
    assert generations == sorted(set(generations)) and 1 <= generations[0] and generations[-1] <= 50
    assert 1 in {b - a for a, b in zip(generations, generations[1:])}, generations


@pytest.mark.parametrize("bad, message", [
    (dict(mid=(3000.0, 4000.0)), "same cell"),
    (dict(mid=(1e9, 5.0)), "off the map"),
    (dict(start=(float("nan"), 0.0)), "finite"),
    (dict(population=100000), "population"),
    (dict(selection_rule="best_guess"), "selection_rule"),
])
def test_malformed_goals_are_aborted_with_a_clear_message(graph, bad, message):
    node, procs = graph
    points = dict(start=(3000.0, 4000.0), mid=(25000.0, 40000.0), end=(42000.0, 8000.0))
    fields = {k: v for k, v in bad.items() if k not in points}
    points.update({k: v for k, v in bad.items() if k in points})
    response, _ = send(node, goal(points["start"], points["mid"], points["end"], **fields))
    assert not response.result.success and message in response.result.message
    assert procs[1].alive()


def test_cancel_is_honoured(graph):
    node, _ = graph
    response, feedback = send(node, goal((3000.0, 4000.0), (25000.0, 40000.0), (42000.0, 8000.0), generations=4000),
                              cancel_after=2)
    assert not response.result.success and "cancelled" in response.result.message
    assert feedback[-1].generation < 4000


def test_a_batch_answers_every_job_in_order_and_a_bad_job_does_not_spoil_the_others(graph):
    node, procs = graph
    trips = [((3000.0, 4000.0), (25000.0, 40000.0), (42000.0, 8000.0)),
             ((3000.0, 4000.0), (1e9, 5.0), (42000.0, 8000.0)),            # mid off the map
             ((40000.0, 40000.0), (10000.0, 30000.0), (40000.0, 40000.0))]  # out and back
    jobs = [TripletJob(start=Point(x=s[0], y=s[1]), mid=Point(x=m[0], y=m[1]), end=Point(x=e[0], y=e[1]),
                       seed=3, job_id=f"b{k}") for k, (s, m, e) in enumerate(trips)]
    response, feedback = send(node, PlanTriplets.Goal(jobs=jobs, omit_pareto=True), action=PlanTriplets,
                              name=names.PLAN_TRIPLETS)
    result = response.result
    assert result.success and result.planner_name == PLANNER
    assert [s.job_id for s in result.solutions] == ["b0", "b1", "b2"]
    first, bad, third = result.solutions
    assert first.success and third.success and not first.pareto and len(first.pareto_cost) >= 1
    assert not bad.success and bad.code == TripletSolution.CODE_BAD_GOAL and "off the map" in bad.message
    single, _ = send(node, goal(*trips[0], omit_pareto=True))       # same job, same seed: same answer
    assert single.result.full_cost == first.full_cost and len(single.result.waypoints) == len(first.waypoints)
    assert [f.jobs_done for f in feedback] == sorted(f.jobs_done for f in feedback)
    assert all(f.jobs_total == 3 for f in feedback) and procs[1].alive()


def test_a_batch_with_bad_shared_settings_is_aborted_with_a_clear_message(graph):
    node, procs = graph
    jobs = [TripletJob(start=Point(x=3000.0, y=4000.0), mid=Point(x=25000.0, y=40000.0),
                       end=Point(x=42000.0, y=8000.0), seed=1, job_id="x")]
    response, _ = send(node, PlanTriplets.Goal(jobs=jobs, population=100000), action=PlanTriplets,
                       name=names.PLAN_TRIPLETS)
    assert not response.result.success and response.result.code == PlanTriplets.Result.CODE_BAD_GOAL
    assert "population" in response.result.message and procs[1].alive()


def test_a_goal_naming_a_revealed_pop_up_threat_is_planned_around_its_kill_ring(graph):
    node, procs = graph
    points = ((4000.0, 21000.0), (40000.0, 23000.0), (22000.0, 42000.0))     # the first leg crosses the threat
    unaware, _ = send(node, goal(*points, omit_pareto=True))
    aware, _ = send(node, goal(*points, omit_pareto=True, revealed_threats=[0], avoid_margin_m=500.0))
    assert unaware.result.success and aware.result.success, aware.result.message
    assert unaware.result.measures.kill == 0.0         # the served layers know no threat

    def closest(result):
        xy = np.array([(p.x, p.y) for p in result.waypoints])
        t = np.linspace(0.0, 1.0, 50)[:, None, None]
        along = (xy[:-1] + t * (xy[1:] - xy[:-1])).reshape(-1, 2)     # every leg, sampled
        return float(np.hypot(along[:, 0] - 22000.0, along[:, 1] - 22000.0).min())
    assert closest(unaware.result) < 4000.0 < 4500.0 < closest(aware.result)
    assert aware.result.measures.kill == 0.0
    wrong, _ = send(node, goal(*points, revealed_threats=[1]))
    assert not wrong.result.success and "revealed_threats: [1]" in wrong.result.message and procs[1].alive()
    negative, _ = send(node, goal(*points, revealed_threats=[0], avoid_margin_m=-1.0))
    assert not negative.result.success and "avoid_margin_m: must be >= 0" in negative.result.message
