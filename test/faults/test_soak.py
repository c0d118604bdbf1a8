"""Soak: short missions one after another from one long-lived process (the launcher run
in-process, as a mission service would). After each: every process it started is gone, no
Fast DDS shared-memory segment it made is left in /dev/shm, no participant is left on its
domain, and its bag reads with rosbags and the mcap library; the launcher process's resident
memory grows by at most 10 % from the 2nd mission to the last. `make test-faults` flies 20
(3 with SWARM_FUZZ_SCALE below 1); `make test` leaves it out (marker `long`)."""
import json
import os
import signal
import time

import pytest
import yaml

from swarm_bringup.bag import open_reader
from swarm_contracts.names import is_state_topic
from swarm_processes import in_ros_env, isolated_ros_env, lease_domain, processes_with, release_domain, shared_memory_mapped

pytestmark = pytest.mark.long

SCALE = float(os.environ.get("SWARM_FUZZ_SCALE", "1"))
MISSIONS = 20 if SCALE >= 1.0 else 3
ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MISSION = {
    "name": "soak", "depot": {"x": 4000.0, "y": 4000.0},
    "targets": [{"x": 6500.0, "y": 6000.0}, {"x": 2000.0, "y": 6500.0}],
    "vehicles": {"capacity": 1}, "subswarm_uavs": [4, 4],
    "router": {"population": 4, "generations": 2, "seed": 1},
    "simulation": {"schedule": "warp", "duration_s": 600.0, "formation": {"swarmHeight": 1}},
}


def rss_kb() -> int:
    with open("/proc/self/status") as handle:
        return next(int(line.split()[1]) for line in handle if line.startswith("VmRSS:"))


def shm_segments() -> set:
    return {name for name in os.listdir("/dev/shm") if name.startswith(("fastrtps_", "sem.fastrtps_", "fast_datasharing"))}


def segment(name: str) -> str:
    """The segment a Fast DDS /dev/shm file belongs to (its lock file and mutex with it)."""
    return name.removeprefix("sem.").removesuffix("_mutex").removesuffix("_el")


def in_use(names) -> set:
    """Those of `names` whose segment another live process maps: another graph's (a test or
    mission running beside the soak), not one this soak left behind. This process is not asked:
    a participant the long-lived launcher leaks maps its segments here, and must count."""
    others = (pid for pid in filter(str.isdigit, os.listdir("/proc")) if int(pid) != os.getpid())
    mapped = set().union(*map(shared_memory_mapped, others))
    return {name for name in names if segment(name) in mapped}


def started_here() -> dict:
    """The processes this test started that still run: every node a launcher starts inherits
    this process's environment, with the session's marker (test/conftest.py)."""
    return processes_with("SWARM_TEST_SESSION", os.environ["SWARM_TEST_SESSION"])


def participants_left(domain) -> list:
    """Nodes still seen on the mission's domain, after discovery had time to hear them (the
    domain leased again meanwhile, so that no graph starting beside the soak takes it)."""
    import rclpy
    lease_domain(domain)
    try:
        with in_ros_env(isolated_ros_env(domain)):
            rclpy.init()
            try:
                node = rclpy.create_node("soak_probe")
                end = time.monotonic() + 3.0
                while time.monotonic() < end:
                    rclpy.spin_once(node, timeout_sec=0.1)
                names = [n for n, _ in node.get_node_names_and_namespaces() if n != "soak_probe"]
                node.destroy_node()
                return names
            finally:
                rclpy.try_shutdown()
    finally:
        release_domain(domain)


def test_missions_in_a_row_leave_nothing_behind(tmp_path, capfd):
    from mcap.reader import make_reader

    from swarm_bringup.mission import main as mission_main
    (tmp_path / "mission.yaml").write_text(yaml.safe_dump(MISSION))
    (tmp_path / "terrain.yaml").write_text(yaml.safe_dump({"terrain_server": {"ros__parameters": dict(
        terrain_source="synthetic", cell_size=250.0, synthetic_rows=32, synthetic_cols=32, synthetic_relief=200.0,
        synthetic_base=200.0, synthetic_seed=9, threats_file="", clearance=60.0, hideability_radius=800.0,
        layer_cache_dir=str(tmp_path / "cache"))}}))
    before = shm_segments()
    memory = []
    cwd, sigterm = os.getcwd(), signal.getsignal(signal.SIGTERM)     # the launcher sets its own
    os.chdir(ROOT)
    try:
        for k in range(MISSIONS):
            code = mission_main([str(tmp_path / "mission.yaml"), "--planners", "1", "--hosts", "1",
                                 "--terrain-config", str(tmp_path / "terrain.yaml"), "--bags", str(tmp_path / f"bags_{k}"),
                                 "--log-dir", str(tmp_path / f"logs_{k}"), "--timeout", "300"])
            captured = capfd.readouterr()
            out = captured.out
            assert code == 0, f"mission {k + 1}: exit {code}\n{out[-3000:]}\n{captured.err[-3000:]}"
            assert not started_here(), f"mission {k + 1}: processes left: {started_here()}"
            left = shm_segments() - before
            left -= in_use(left)
            assert not left, f"mission {k + 1}: shared memory left in /dev/shm: {sorted(left)}"
            bag = next((tmp_path / f"bags_{k}").iterdir())
            domain = json.load(open(bag / "stages.json"))["ros_domain_id"]     # as the launcher wrote it
            assert participants_left(domain) == [], f"mission {k + 1}: nodes left on domain {domain}"
            reader = open_reader(str(bag))
            states = sum(c.msgcount for c in reader.connections if is_state_topic(c.topic))
            reader.close()
            mcap_file = next(p for p in bag.iterdir() if p.suffix == ".mcap")
            with open(mcap_file, "rb") as handle:
                assert sum(1 for _ in make_reader(handle).iter_messages()) > states > 0
            memory.append(rss_kb())
            print(f"soak: mission {k + 1}/{MISSIONS} clean, launcher RSS {memory[-1] / 1024:.1f} MB")
    finally:
        os.chdir(cwd)
        signal.signal(signal.SIGTERM, sigterm)
    growth = (memory[-1] - memory[1]) / memory[1]
    print(f"soak: {MISSIONS} missions, launcher RSS {memory[1] / 1024:.1f} MB after the 2nd, "
          f"{memory[-1] / 1024:.1f} MB after the last ({100 * growth:+.1f} %)")
    assert growth <= 0.10
