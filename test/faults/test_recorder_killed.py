"""Fault: the recorder killed with SIGKILL. The bag keeps every chunk it closed (one per
flush period) and, after `reindex`, reads with both rosbags and the mcap library."""
import os
import subprocess
import sys
import time

import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from swarm_bringup.bag import needs_reindex, open_reader
from swarm_contracts import names
from swarm_msgs.msg import Tick
from swarm_processes import NodeProcess, crash_safe_env, in_ros_env, isolated_ros_env, wait_ready

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def test_killed_recorder_leaves_a_readable_bag(tmp_path):
    env = isolated_ros_env()
    recorder = NodeProcess("swarm_bringup", names.RECORDER, [        # SIGKILLed: no shared memory
        "--ros-args", "-p", f"output_dir:={tmp_path}", "-p", "bag_name:=killed",
        "-p", "flush_period_s:=0.5"], env=crash_safe_env(env, ROOT), log_path=str(tmp_path / "recorder.log"))
    published = 0
    try:
        wait_ready(env, {names.RECORDER: recorder}, 30.0)
        with in_ros_env(env):
            rclpy.init()
            node = rclpy.create_node("tick_source")
            pub = node.create_publisher(Tick, names.TICK, QoSProfile(
                depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE))
            deadline = time.monotonic() + 30.0
            while not node.get_subscriptions_info_by_topic(names.TICK) and time.monotonic() < deadline:
                rclpy.spin_once(node, timeout_sec=0.1)
            assert node.get_subscriptions_info_by_topic(names.TICK), "recorder never subscribed"
            mcap = next(p for p in (tmp_path / "killed").iterdir() if p.suffix == ".mcap")
            size = mcap.stat().st_size
            for tick in range(400):
                pub.publish(Tick(tick=tick, step_s=0.5, window=1))
                published += 1
                rclpy.spin_once(node, timeout_sec=0.01)
            # kill on the recorder's own progress: once its bag has grown since the ticks began
            # (a chunk of them flushed; under load it may have flushed them all while they were
            # sent), not after a wall-clock sleep
            deadline = time.monotonic() + 30.0
            while mcap.stat().st_size <= size and time.monotonic() < deadline:
                rclpy.spin_once(node, timeout_sec=0.05)
            assert mcap.stat().st_size > size, "the recorder flushed none of the ticks"
            recorder.kill()                               # SIGKILL: no close, no metadata.yaml
            node.destroy_node()
            rclpy.try_shutdown()
    finally:
        recorder.stop()
        rclpy.try_shutdown()      # a failed check must not leave this process's context to the next test
    bag = str(tmp_path / "killed")
    assert needs_reindex(bag)
    tool = subprocess.run([sys.executable, "-m", "swarm_bringup.bag", bag], capture_output=True, text=True)
    assert tool.returncode == 0 and "recovered" in tool.stdout, tool.stdout + tool.stderr
    reader = open_reader(bag)
    ticks = [conn for conn in reader.connections if conn.topic == names.TICK]
    got = sum(1 for _ in reader.messages(connections=ticks))
    reader.close()
    assert 0 < got <= published
    from mcap.reader import make_reader
    mcap = [f for f in os.listdir(bag) if f.endswith(".mcap")][0]
    with open(os.path.join(bag, mcap), "rb") as handle:
        assert sum(1 for _ in make_reader(handle).iter_messages(topics=[names.TICK])) == got
