"""Fuzzing: 1,000 malformed or extreme PlanTriplet goals to a live planner, 1,000
QueryVisibility requests to a live terrain server, 300 mutated mission files to the mission
loader (the router's and the launcher's). No process crashes; every refusal says what is
wrong."""
import copy
import math
import os
import random
import textwrap

import pytest
import rclpy
import yaml
from geometry_msgs.msg import Point
from rclpy.action import ActionClient

from router.mission import MissionError, load_mission
from swarm_bringup.mission import MissionFailed, read_mission
from swarm_contracts import names
from swarm_msgs.action import PlanTriplet
from swarm_msgs.srv import QueryVisibility
from swarm_processes import NodeProcess, in_ros_env, isolated_ros_env, wait_ready

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
# `make test-faults` runs the full counts; `make test` sets SWARM_FUZZ_SCALE=0.2 to fit its time
SCALE = float(os.environ.get("SWARM_FUZZ_SCALE", "1"))
GOALS = int(1000 * SCALE)
QUERIES = int(1000 * SCALE)
MISSIONS = 300
EXTREMES = [float("nan"), float("inf"), -float("inf"), 1e308, -1e308, -1.0, 0.0, 1e-300, 5e5]
PLANNER = "planner_fuzz"


@pytest.fixture(scope="module")
def graph(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fuzz")
    (tmp / "terrain.yaml").write_text(textwrap.dedent(f"""\
        terrain_server:
          ros__parameters:
            terrain_source: synthetic
            cell_size: 500.0
            synthetic_rows: 30
            synthetic_cols: 30
            synthetic_seed: 4
            threats_file: ""
            hideability_radius: 1000.0
            layer_cache_dir: {tmp}/cache
        """))
    env = isolated_ros_env()
    server = NodeProcess(names.TERRAIN_SERVER, names.TERRAIN_SERVER,
                         ["--ros-args", "--params-file", str(tmp / "terrain.yaml")], env=env, log_path=str(tmp / "terrain.log"))
    planner = NodeProcess("path_planner", names.PLANNER,
                          ["--ros-args", "--params-file", os.path.join(ROOT, "config/planner.yaml"), "-r", f"__node:={PLANNER}"],
                          env=env, log_path=str(tmp / "planner.log"))
    try:
        wait_ready(env, {PLANNER: planner}, 300.0)
        with in_ros_env(env):
            rclpy.init()
            node = rclpy.create_node("fuzzer")
            yield dict(node=node, server=server, planner=planner)
            node.destroy_node()
            rclpy.try_shutdown()
    finally:
        planner.stop()
        server.stop()


def fuzz_point(rng):
    choice = rng.random()
    if choice < 0.3:
        return Point(x=rng.choice(EXTREMES), y=rng.uniform(0, 15000), z=0.0)
    if choice < 0.5:
        return Point(x=rng.uniform(-5e4, 6e4), y=rng.uniform(-5e4, 6e4), z=rng.choice(EXTREMES))
    return Point(x=rng.uniform(0, 15000), y=rng.uniform(0, 15000), z=0.0)


def fuzz_goal(rng):
    goal = PlanTriplet.Goal()
    goal.start, goal.mid, goal.end = fuzz_point(rng), fuzz_point(rng), fuzz_point(rng)
    if rng.random() < 0.2:
        goal.mid = goal.start
    for name in ("alpha", "beta", "delta", "lambda_kill", "omega", "turn_limit"):
        if rng.random() < 0.25:
            setattr(goal, name, rng.choice(EXTREMES))
    goal.population = rng.choice([0, 1, 3, 4, 5, 10**6, 2**32 - 1])
    goal.generations = rng.choice([0, 1, 2, 5001, 2**32 - 1])
    if rng.random() < 0.3:
        goal.selection_rule = rng.choice(["", "min_cost", "bogus", "x" * 500, "\u00e9\u00e8"])
    goal.seed = rng.randrange(2**64)
    goal.feedback_period = rng.choice([0, 1, 2**32 - 1])
    goal.omit_pareto = True
    # keep the valid goals cheap: the point is the refusals, not 1,000 full solves
    if goal.population not in (4, 5) or goal.generations not in (1, 2):
        if rng.random() < 0.5:
            goal.population, goal.generations = 4, 1
    return goal


def test_a_thousand_bad_goals_never_crash_the_planner(graph):
    node = graph["node"]
    client = ActionClient(node, PlanTriplet, names.planner_action(PLANNER, names.PLAN_TRIPLET))
    assert client.wait_for_server(timeout_sec=60.0)
    rng = random.Random(7)
    refused = solved = 0
    for i in range(GOALS):
        goal = fuzz_goal(rng)
        sent = client.send_goal_async(goal)
        rclpy.spin_until_future_complete(node, sent, timeout_sec=30.0)
        handle = sent.result()
        assert handle is not None, f"goal {i}: no answer"
        if not handle.accepted:
            refused += 1
            continue
        done = handle.get_result_async()
        rclpy.spin_until_future_complete(node, done, timeout_sec=60.0)
        result = done.result()
        assert result is not None, f"goal {i}: no result"
        if result.result.success:
            solved += 1
            assert all(math.isfinite(p.x) and math.isfinite(p.y) for p in result.result.waypoints)
        else:
            refused += 1
            message = result.result.message
            assert message and "Traceback" not in message, f"goal {i}: {message!r}"
    assert graph["planner"].alive(), graph["planner"].log_text()[-2000:]
    assert refused > GOALS / 3 and solved > 0
    client.destroy()


def test_a_thousand_bad_visibility_queries_never_crash_the_server(graph):
    node = graph["node"]
    client = node.create_client(QueryVisibility, names.QUERY_VISIBILITY)
    assert client.wait_for_service(timeout_sec=60.0)
    rng = random.Random(11)
    refused = 0
    for i in range(QUERIES):
        request = QueryVisibility.Request()
        request.mode = rng.choice([0, 1, 1, 2, 255])
        request.points = [fuzz_point(rng) for _ in range(rng.choice([0, 1, 2, 5, 50]))]
        request.clearance = rng.choice([-1.0, 0.0, 60.0] + EXTREMES)
        future = client.call_async(request)
        rclpy.spin_until_future_complete(node, future, timeout_sec=30.0)
        response = future.result()
        assert response is not None, f"query {i}: no answer"
        if not response.success:
            refused += 1
            assert response.message and "Traceback" not in response.message
        else:
            n = len(request.points) - (1 if request.mode == 1 and request.points else 0)
            assert len(response.visible_threat_count) == max(n, 0) or request.mode == 1
    assert graph["server"].alive(), graph["server"].log_text()[-2000:]
    assert refused > QUERIES / 4


def mutate(doc, rng):
    doc = copy.deepcopy(doc)
    paths = []

    def walk(value, path):
        paths.append(path)
        if isinstance(value, dict):
            for k, v in value.items():
                walk(v, path + [k])
        elif isinstance(value, list):
            for k, v in enumerate(value):
                walk(v, path + [k])
    walk(doc, [])
    path = rng.choice(paths[1:])
    parent = doc
    for key in path[:-1]:
        parent = parent[key]
    action = rng.random()
    if action < 0.25:
        del parent[path[-1]]
    else:
        parent[path[-1]] = rng.choice([None, "east", -1, 0, 1e400, float("nan"), [], {}, [1, 2],
                                       True, 10**12, -1e9, "", {"x": 1}])
    return doc


def test_mutated_mission_files_get_clear_errors(tmp_path):
    with open(os.path.join(ROOT, "config", "missions", "default.yaml")) as handle:
        base = yaml.safe_load(handle)
    rng = random.Random(3)
    errors = 0
    for i in range(MISSIONS):
        path = tmp_path / f"m{i}.yaml"
        if i % 25 == 0:
            path.write_text("name: [unclosed\n  targets: {")     # not YAML at all
        else:
            path.write_text(yaml.safe_dump(mutate(base, rng)))
        for loader, error in ((load_mission, MissionError), (read_mission, MissionFailed)):
            try:
                loader(str(path))
            except error as exc:
                errors += 1
                assert str(path) in str(exc) and "Traceback" not in str(exc), str(exc)
    assert errors > MISSIONS
