import os
import socket
import subprocess
import sys

import pytest

from swarm_contracts import names
from swarm_processes import (
    CRASH_SAFE_PROFILE,
    DOMAINS,
    RTPS_DOMAIN_GAIN,
    RTPS_PORT_BASE,
    NodeProcess,
    crash_safe_env,
    default_middleware,
    domains_in_use,
    executable,
    isolated_ros_env,
    lease_domain,
    release_domain,
    shared_memory_mapped,
    wait_ready,
)

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))


def test_isolated_env_has_its_own_domain_and_loopback_discovery():
    env = isolated_ros_env(domain_id=57, base={"ROS_LOCALHOST_ONLY": "1"})
    assert env["ROS_DOMAIN_ID"] == "57"
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert "ROS_LOCALHOST_ONLY" not in env


def test_a_leased_domain_is_not_handed_out_again_until_released():
    first = int(isolated_ros_env()["ROS_DOMAIN_ID"])
    assert first in DOMAINS
    with pytest.raises(RuntimeError, match=f"ROS_DOMAIN_ID {first} is held"):
        lease_domain(first)
    others = [lease_domain() for _ in range(5)]
    assert first not in others and len(set(others)) == 5
    release_domain(first)
    assert lease_domain(first) == first
    for domain in others + [first]:
        release_domain(domain)


def test_a_domain_leased_by_another_process_is_free_once_it_is_killed():
    """The lease is an flock: the kernel drops it when its holder dies, even by SIGKILL."""
    code = "import sys, time; from swarm_processes import lease_domain; print(lease_domain(), flush=True); time.sleep(60)"
    holder = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        domain = int(holder.stdout.readline())
        with pytest.raises(RuntimeError, match="held by another running graph"):
            lease_domain(domain)
    finally:
        holder.kill()
        holder.wait(timeout=10)
    assert lease_domain(domain) == domain
    release_domain(domain)


def test_a_domain_with_a_dds_port_bound_is_not_drawn():
    """A socket on a domain's RTPS ports (a participant no lease covers: a process left running,
    another container on this network) takes that domain out of the draw; asked for by
    number, it is still handed out (the caller chose it). Drawn among a few domains, so that the
    graphs of tests running beside this one still find theirs."""
    free = sorted(set(DOMAINS) - domains_in_use())
    taken = free[len(free) // 2]
    among = [taken] + [d for d in free if d != taken][:3]
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", RTPS_PORT_BASE + RTPS_DOMAIN_GAIN * taken + 11))      # a participant's user unicast port
    try:
        assert taken in domains_in_use()
        with pytest.raises(RuntimeError, match="DDS participants on this network"):
            lease_domain(among=[taken])
        for _ in range(12):             # drawn at random: unfiltered, `taken` would come up
            domain = lease_domain(among=among)
            release_domain(domain)
            assert domain != taken
        assert lease_domain(taken) == taken
        release_domain(taken)
    finally:
        sock.close()


def test_crash_safe_env_leaves_loopback_discovery_to_its_profile():
    env = crash_safe_env(isolated_ros_env(base={"FASTDDS_BUILTIN_TRANSPORTS": "SHM"}), ROOT)
    assert env["FASTRTPS_DEFAULT_PROFILES_FILE"] == os.path.join(ROOT, CRASH_SAFE_PROFILE)
    assert os.path.isfile(env["FASTRTPS_DEFAULT_PROFILES_FILE"])
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SYSTEM_DEFAULT"    # LOCALHOST adds shared memory back
    assert "FASTDDS_BUILTIN_TRANSPORTS" not in env


@pytest.mark.parametrize("crash_safe", [False, True])
def test_a_crash_safe_node_maps_no_shared_memory_and_is_found_on_loopback(tmp_path, crash_safe):
    """A SIGKILLed process cannot leave a shared-memory lock held if it never maps one; a
    probe on the usual loopback discovery still finds its service."""
    probe_env = isolated_ros_env()
    proc = NodeProcess("terrain_server", "terrain_server",
                       ["--ros-args", "-p", "synthetic_rows:=16", "-p", "synthetic_cols:=16",
                        "-p", f"layer_cache_dir:={tmp_path}", "-p", "hideability_radius:=1500.0"],
                       env=crash_safe_env(probe_env, ROOT) if crash_safe else probe_env,
                       log_path=str(tmp_path / "node.log"))
    try:
        wait_ready(probe_env, {names.TERRAIN_SERVER: proc}, 60.0)
        mapped = sorted(name for name in shared_memory_mapped(proc.pid) if name.startswith("fastrtps_"))
        found = subprocess.run([sys.executable, "-c", FIND_SERVICE], env=probe_env, timeout=60).returncode == 0
    finally:
        proc.stop()
    assert (mapped == []) == crash_safe, mapped
    assert found, f"the probe did not find {names.GET_TERRAIN}"


FIND_SERVICE = """
import rclpy, sys
from swarm_contracts import names
from swarm_contracts.exits import EXIT_FAILED, EXIT_OK
from swarm_msgs.srv import GetTerrain
rclpy.init()
node = rclpy.create_node("probe")
sys.exit(EXIT_OK if node.create_client(GetTerrain, names.GET_TERRAIN).wait_for_service(timeout_sec=20) else EXIT_FAILED)
"""


def test_unknown_executable_is_a_clear_error():
    with pytest.raises(FileNotFoundError, match="no_such_pkg/no_such_exe not found"):
        executable("no_such_pkg", "no_such_exe")


def test_a_started_node_is_stopped_by_its_pid(tmp_path):
    env = isolated_ros_env()
    proc = NodeProcess("terrain_server", "terrain_server",
                       ["--ros-args", "-p", "synthetic_rows:=16", "-p", "synthetic_cols:=16",
                        "-p", f"layer_cache_dir:={tmp_path}", "-p", "hideability_radius:=1500.0"],
                       env=env, log_path=str(tmp_path / "node.log"))
    wait_ready(env, {names.TERRAIN_SERVER: proc}, 60.0)
    assert proc.stop() == 0
    assert not proc.alive()


def _without_cyclonedds(env):
    """`env` as on a machine where set-up could not build Cyclone DDS: no prefix holds it."""
    env = dict(env)
    env["AMENT_PREFIX_PATH"] = os.pathsep.join(
        p for p in env.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if "rmw_cyclonedds" not in p)
    return env


def test_the_default_middleware_is_cyclonedds_where_it_is_built_else_fastdds_with_one_line(monkeypatch):
    assert default_middleware() == ("cyclonedds", "")           # make setup builds it
    monkeypatch.setattr(os, "environ", _without_cyclonedds(os.environ))
    middleware, why = default_middleware()
    assert middleware == "fastdds" and "\n" not in why and why.endswith("using Fast DDS"), why


@pytest.mark.parametrize("cyclone_built", [True, False])
def test_the_launcher_runs_on_the_default_middleware_or_says_why_not(tmp_path, cyclone_built):
    """The launcher's first lines on a mission it then refuses (no such file): the middleware
    it runs on, or the one line that says Cyclone DDS is missing and Fast DDS is used."""
    env = isolated_ros_env()
    env = env if cyclone_built else _without_cyclonedds(env)
    out = subprocess.run([executable("swarm_bringup", "mission"), str(tmp_path / "none.yaml")], env=env,
                         capture_output=True, text=True, timeout=60)
    release_domain(env)
    assert out.returncode != 0 and "none.yaml" in out.stderr, out.stderr
    if cyclone_built:
        assert "mission: middleware cyclonedds" in out.stdout, out.stdout
    else:
        lines = [line for line in out.stdout.splitlines() if "Cyclone DDS not available" in line]
        assert len(lines) == 1 and "using Fast DDS" in lines[0], out.stdout
        assert "middleware cyclonedds" not in out.stdout
