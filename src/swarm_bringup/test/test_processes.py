import os
import subprocess
import sys

import pytest

from swarm_processes import CRASH_SAFE_PROFILE, NodeProcess, crash_safe_env, executable, isolated_ros_env

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))


def test_isolated_env_has_its_own_domain_and_loopback_discovery():
    env = isolated_ros_env(domain_id=57, base={"ROS_LOCALHOST_ONLY": "1"})
    assert env["ROS_DOMAIN_ID"] == "57"
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert "ROS_LOCALHOST_ONLY" not in env


def test_crash_safe_env_leaves_loopback_discovery_to_its_profile():
    env = crash_safe_env(isolated_ros_env(base={"FASTDDS_BUILTIN_TRANSPORTS": "SHM"}), ROOT)
    assert env["FASTRTPS_DEFAULT_PROFILES_FILE"] == os.path.join(ROOT, CRASH_SAFE_PROFILE)
    assert os.path.isfile(env["FASTRTPS_DEFAULT_PROFILES_FILE"])
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SYSTEM_DEFAULT"    # LOCALHOST adds shared memory back
    assert "FASTDDS_BUILTIN_TRANSPORTS" not in env


def shared_memory_mapped(pid):
    with open(f"/proc/{pid}/maps") as handle:
        return sorted({line.split()[-1] for line in handle if "/dev/shm/fastrtps_" in line})


@pytest.mark.parametrize("crash_safe", [False, True])
def test_a_crash_safe_node_maps_no_shared_memory_and_is_found_on_loopback(tmp_path, crash_safe):
    """A SIGKILLed process cannot leave a shared-memory lock held if it never maps one; a
    probe on the usual loopback discovery still finds its service."""
    probe_env = isolated_ros_env()
    proc = NodeProcess("terrain_server", "terrain_server",
                       ["--ros-args", "-p", "synthetic_rows:=16", "-p", "synthetic_cols:=16",
                        "-p", f"cache_dir:={tmp_path}", "-p", "hideability_radius:=1500.0"],
                       env=crash_safe_env(probe_env, ROOT) if crash_safe else probe_env,
                       log_path=str(tmp_path / "node.log"))
    try:
        assert proc.wait_for_log("ready", timeout=60), proc.log_text()
        mapped = shared_memory_mapped(proc.pid)
        found = subprocess.run([sys.executable, "-c", FIND_SERVICE], env=probe_env, timeout=60).returncode == 0
    finally:
        proc.stop()
    assert (mapped == []) == crash_safe, mapped
    assert found, "the probe did not find /terrain_server/get_terrain"


FIND_SERVICE = """
import rclpy, sys
from swarm_msgs.srv import GetTerrain
rclpy.init()
node = rclpy.create_node("probe")
sys.exit(0 if node.create_client(GetTerrain, "/terrain_server/get_terrain").wait_for_service(timeout_sec=20) else 1)
"""


def test_unknown_executable_is_a_clear_error():
    with pytest.raises(FileNotFoundError, match="no_such_pkg/no_such_exe not found"):
        executable("no_such_pkg", "no_such_exe")


def test_a_started_node_is_stopped_by_its_pid(tmp_path):
    env = isolated_ros_env()
    proc = NodeProcess("terrain_server", "terrain_server",
                       ["--ros-args", "-p", "synthetic_rows:=16", "-p", "synthetic_cols:=16",
                        "-p", f"cache_dir:={tmp_path}", "-p", "hideability_radius:=1500.0"],
                       env=env, log_path=str(tmp_path / "node.log"))
    assert proc.wait_for_log("ready", timeout=60), proc.log_text()
    assert proc.stop() == 0
    assert not proc.alive()
