import pytest

from swarm_processes import NodeProcess, executable, isolated_ros_env


def test_isolated_env_has_its_own_domain_and_loopback_discovery():
    env = isolated_ros_env(domain_id=57, base={"ROS_LOCALHOST_ONLY": "1"})
    assert env["ROS_DOMAIN_ID"] == "57"
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert "ROS_LOCALHOST_ONLY" not in env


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
