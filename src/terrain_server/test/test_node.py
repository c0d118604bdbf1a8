"""The terrain_server node over real rclpy/Fast DDS, in its own process and ROS domain."""
import contextlib
import textwrap

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import Point
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from visualization_msgs.msg import MarkerArray

from swarm_contracts import names
from swarm_contracts.exits import EXIT_BAD_INPUT
from swarm_contracts.status import READY, StatusBoard
from swarm_msgs.srv import GetTerrain, QueryVisibility
from swarm_processes import NodeProcess, in_ros_env, isolated_ros_env
from terrain_server.client import layers_of

PARAMS = """
terrain_server:
  ros__parameters:
    terrain_source: synthetic
    cell_size: 500.0
    synthetic_rows: 40
    synthetic_cols: 40
    synthetic_seed: 4
    threats_file: {threats}
    clearance: 50.0
    hideability_radius: 2500.0
    layer_cache_dir: {cache}
"""
THREATS = """
threats:
  - {name: radar, x: 10000.0, y: 10000.0, antenna_height: 10.0, detect_radius: 6000.0, kill_radius: 3000.0, lethality: 0.7}
"""


def write_config(tmp_path, threats=THREATS, **overrides):
    (tmp_path / "threats.yaml").write_text(textwrap.dedent(threats))
    text = PARAMS.format(threats=tmp_path / "threats.yaml", cache=tmp_path / "cache")
    for key, value in overrides.items():
        text += f"    {key}: {value}\n"
    path = tmp_path / "terrain.yaml"
    path.write_text(text)
    return path


@pytest.fixture
def ros_env():
    with in_ros_env(isolated_ros_env()) as env:
        rclpy.init()
        yield env
        rclpy.try_shutdown()


def call(node, client, request, timeout=20.0):
    assert client.wait_for_service(timeout_sec=timeout), "service not available"
    future = client.call_async(request)
    rclpy.spin_until_future_complete(node, future, timeout_sec=timeout)
    assert future.done(), "no response"
    return future.result()


@contextlib.contextmanager
def serving(tmp_path, ros_env, threats=THREATS):
    """A terrain server on `threats`, a client node, and its GetTerrain answer with layers;
    the node destroyed and the server stopped (exit 0) afterwards."""
    server = NodeProcess("terrain_server", "terrain_server",
                         ["--ros-args", "--params-file", str(write_config(tmp_path, threats))],
                         env=ros_env, log_path=str(tmp_path / "server.log"))
    node = rclpy.create_node("terrain_test_client")
    try:
        StatusBoard(node).wait_for(names.TERRAIN_SERVER, READY, 60.0, proc=server)
        terrain = call(node, node.create_client(GetTerrain, names.GET_TERRAIN), GetTerrain.Request(include_layers=True))
        yield node, server, terrain
    finally:
        node.destroy_node()
        assert server.stop() == 0


def test_services_and_latched_markers(tmp_path, ros_env):
    with serving(tmp_path, ros_env) as (node, server, terrain):
        assert terrain.success
        assert (terrain.grid.rows, terrain.grid.cols) == (40, 40)
        assert len(terrain.elevation) == len(terrain.terrain) == 1600
        assert [t.name for t in terrain.threats] == ["radar"]
        query = node.create_client(QueryVisibility, names.QUERY_VISIBILITY)
        ok = call(node, query, QueryVisibility.Request(
            mode=QueryVisibility.Request.MODE_SEGMENTS, clearance=-1.0,
            points=[Point(x=4000.0, y=10000.0), Point(x=16000.0, y=10000.0)]))
        assert ok.success and ok.visible_threats == ["radar"] and ok.exposure_length[0] > 0
        bad = call(node, query, QueryVisibility.Request(mode=0, points=[Point(x=float("nan"), y=1.0)]))
        assert not bad.success and "points[0]" in bad.message
        off = call(node, query, QueryVisibility.Request(mode=0, points=[Point(x=1e7, y=1.0)]))
        assert not off.success and "off the grid" in off.message
        assert server.alive()                       # a bad request never stops the server

        received = []
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        node.create_subscription(MarkerArray, names.TERRAIN_MARKERS, received.append, latched)
        for _ in range(100):
            rclpy.spin_once(node, timeout_sec=0.1)
            if received:
                break
        namespaces = {m.ns for m in received[0].markers}
        assert {"terrain", "detect_ring", "kill_ring"} <= namespaces


def test_a_pop_up_threat_is_in_no_served_layer_but_its_mask_is_sent(tmp_path, ros_env):
    popup = THREATS + ("  - {name: popup, x: 5000.0, y: 15000.0, antenna_height: 10.0, detect_radius: 4000.0, "
                       "kill_radius: 2000.0, lethality: 0.9, hidden: true}\n")
    with serving(tmp_path, ros_env, popup) as (_, _, terrain):
        assert [(t.name, t.hidden) for t in terrain.threats] == [("radar", False), ("popup", True)]
        masks = np.asarray(terrain.threat_masked_agl).reshape(2, 40, 40)
        seen = masks <= terrain.clearance
        assert seen[1].any()                                     # the pop-up sees cells ...
        detect = np.asarray(terrain.detect).reshape(40, 40)
        assert np.array_equal(detect, seen[0].astype(np.float32))   # ... counted in no served layer
        layers = layers_of(terrain)
        assert np.array_equal(layers.planned([0, 1]).detect, seen.sum(axis=0).astype(np.float32))


@pytest.mark.parametrize("threats, overrides, message", [
    (THREATS.replace("x: 10000.0", "x: -10.0"), {}, "outside the map"),
    (THREATS, {"clearance": -5.0}, "clearance: must be >= 0"),
    (THREATS.replace("detect_radius: 6000.0", "detect_radius: 0.0"), {}, "detect_radius: must be > 0"),
    (THREATS.replace("lethality: 0.7}", "lethality: 0.7, hidden: 1}"), {}, "radar).hidden: expected true or false"),
    (THREATS, {"terrain_source": "/no/such/dem.hgt"}, "dem_path: no such file"),
])
def test_bad_startup_input_exits_2_with_one_clear_message(tmp_path, ros_env, threats, overrides, message):
    server = NodeProcess("terrain_server", "terrain_server",
                         ["--ros-args", "--params-file", str(write_config(tmp_path, threats, **overrides))],
                         env=ros_env, log_path=str(tmp_path / "server.log"))
    try:
        server.proc.wait(timeout=60)
    finally:
        code = server.stop()
    log = server.log_text()
    assert code == EXIT_BAD_INPUT, log
    assert message in log and "Traceback" not in log
