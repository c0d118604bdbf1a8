"""Every process a system test starts is stopped by the end of its module.

A process left running keeps publishing on a ROS domain that its lease no longer holds, so a
later test that leases that domain takes its messages for its own graph's (CI saw states of
another mission in the equivalence test). Every process started from this session inherits
SWARM_TEST_SESSION; after each module, one still running fails the module with its command
line, and is killed so that it cannot spoil the modules after it."""
import os
import signal
import time

import pytest

MARKER = "SWARM_TEST_SESSION"
GRACE_S = 10.0          # a process that is stopping (its executor shutting down) gets this long


def pytest_configure(config):
    os.environ[MARKER] = str(os.getpid())


def _left_running() -> dict:
    """pid -> command line of every process of this session other than this one."""
    from swarm_processes import processes_with
    return processes_with(MARKER, str(os.getpid()))


@pytest.fixture(scope="module", autouse=True)
def no_process_left_running():
    yield
    end = time.monotonic() + GRACE_S
    left = _left_running()
    while left and time.monotonic() < end:
        time.sleep(0.2)
        left = _left_running()
    for pid in left:
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            pass
    assert not left, "processes left running by this module (killed now): " + "; ".join(
        f"{pid}: {cmd[:300]}" for pid, cmd in sorted(left.items()))


@pytest.fixture
def ros_graph(monkeypatch, tmp_path):
    """(graph, node): a Graph on a leased ROS domain of its own (logs in tmp_path), and this
    process's node on that domain, which the graph spins while it waits; every process it
    started is stopped at the end."""
    import rclpy

    from swarm_bringup.graph import Graph
    from swarm_processes import isolated_ros_env, release_domain
    env = isolated_ros_env()
    for key in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE"):
        monkeypatch.setenv(key, env[key])
    monkeypatch.delenv("ROS_LOCALHOST_ONLY", raising=False)
    rclpy.init()
    node = rclpy.create_node("system_test")
    graph = Graph(env, str(tmp_path), timeout=300.0, what="the test's graph")
    graph.node = node
    try:
        yield graph, node
    finally:
        graph.stop_all()
        node.destroy_node()
        rclpy.try_shutdown()
        release_domain(env)
