"""The workspace is a well-formed colcon workspace that a ROS 2 Jazzy user can build and run."""
import configparser
import os
import pathlib
import subprocess

import pytest
from catkin_pkg.package import parse_package

ROOT = pathlib.Path(__file__).resolve().parents[1]
PYTHON_PACKAGES = ["terrain_server", "path_planner", "router", "uav_agent", "sim_clock", "swarm_bringup"]
EXECUTABLES = {"terrain_server": ["terrain_server", "terrain_summary"], "swarm_bringup": ["mission"]}


@pytest.mark.parametrize("name", PYTHON_PACKAGES + ["swarm_msgs"])
def test_package_manifest_is_format_3_and_named_as_its_folder(name):
    package = parse_package(str(ROOT / "src" / name / "package.xml"))  # validates emails too
    assert package.package_format == 3
    assert package.name == name
    assert package.maintainers and all("@" in m.email for m in package.maintainers)


@pytest.mark.parametrize("name", PYTHON_PACKAGES)
def test_python_package_installs_executables_where_ros2_run_looks(name):
    folder = ROOT / "src" / name
    cfg = configparser.ConfigParser()
    cfg.read(folder / "setup.cfg")
    assert cfg["install"]["install_scripts"] == f"$base/lib/{name}"
    assert (folder / "resource" / name).is_file()
    assert (folder / "test").is_dir()
    for exe in EXECUTABLES.get(name, []):
        assert os.access(ROOT / "install" / name / "lib" / name / exe, os.X_OK), exe


def test_every_interface_builds_and_imports():
    from swarm_msgs.action import PlanTriplet
    from swarm_msgs.msg import MissionPlan, Tick, TickAck, UavState
    from swarm_msgs.srv import GetTerrain, QueryVisibility
    assert UavState.MODE_TURN_SYNC == 2 and Tick.MODE_SYNC == 1
    assert hasattr(PlanTriplet.Result(), "half_cost") and hasattr(MissionPlan(), "routes")
    assert hasattr(TickAck(), "flags") and GetTerrain and QueryVisibility


def test_mission_with_a_bad_mission_file_fails_naming_it():
    result = subprocess.run([str(ROOT / "install/swarm_bringup/lib/swarm_bringup/mission"),
                             "/no/such/mission.yaml", "--log-dir", "/tmp/mission_test_logs"],
                            cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert result.returncode != 0
    assert "mission /no/such/mission.yaml" in result.stderr and "Traceback" not in result.stderr


def test_mission_with_a_missing_dem_fails_showing_the_node_log():
    result = subprocess.run([str(ROOT / "install/swarm_bringup/lib/swarm_bringup/mission"),
                             "--terrain", "/no/such.hgt", "--log-dir", "/tmp/mission_test_logs"],
                            cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert result.returncode != 0
    assert "dem_path: no such file" in result.stderr
