"""A bag that survives any abort (issue 41 item 5): a short mission through the launcher with
one of its processes SIGKILLed in flight, on the mission's own progress (a tick), by this
test, which the launcher does not expect. Whatever died, the bag is closed: its MCAP has its
footer and summary (the stock mcap reader reads it), rosbags opens it, metadata.yaml is
there; where the recorder lived to close it, its /mission/result says INCOMPLETE with the
reason; the launcher exits 1 having stopped every process, the recorder without a traceback.
`make test-faults` kills each node in turn on both middlewares; `make test` the router."""
import os
import signal
import subprocess
import sys
import time

import pytest
import rclpy
import yaml

from swarm_bringup.bag import needs_reindex, open_reader
from swarm_contracts import names
from swarm_contracts.exits import EXIT_FAILED
from swarm_contracts.qos import TICK_QOS
from swarm_contracts.status import READY, StatusBoard
from swarm_msgs.msg import Tick
from swarm_processes import in_ros_env, isolated_ros_env, lease_domain, release_domain

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCALE = float(os.environ.get("SWARM_FUZZ_SCALE", "1"))
MISSION = {
    "name": "abort", "depot": {"x": 22000.0, "y": 22000.0},
    "targets": [{"x": 38000.0, "y": 36000.0}, {"x": 6000.0, "y": 38000.0}, {"x": 38000.0, "y": 6000.0}],
    "vehicles": {"capacity": 2}, "subswarm_uavs": [6, 6],
    "router": {"population": 6, "generations": 2, "seed": 1},
    # lock-step and routes of 50-70 km: a grant a step for some 4,000 steps, so that the flight lasts
    # long enough in wall time for the fault, even on Cyclone DDS (a few milliseconds a step)
    "simulation": {"schedule": "lockstep", "duration_s": 3600.0, "formation": {"swarmHeight": 1}},
}
TERRAIN = dict(terrain_source="synthetic", cell_size=750.0, synthetic_rows=60, synthetic_cols=60, synthetic_relief=300.0,
               synthetic_base=200.0, synthetic_seed=5, threats_file="", clearance=60.0, hideability_radius=3000.0)
KILL_AT_TICK = 100           # 50 s of sim time: in flight, long before the end
VICTIMS = [names.ROUTER] if SCALE < 1.0 else [
    names.ROUTER, names.TERRAIN_SERVER, names.planner_name(0), names.agent_host_name(1), names.SIM_CLOCK,
    names.RECORDER, names.LAUNCHER]
MIDDLEWARES = ["fastdds"] if SCALE < 1.0 else ["fastdds", "cyclonedds"]


def watch_and_kill(env, launcher, victim, timeout=240.0):
    """On the mission's domain: the processes' ready events (their pids), /swarm/tick; SIGKILL
    `victim` once the clock's tick reaches KILL_AT_TICK. The recorder's bag path."""
    with in_ros_env(env):
        rclpy.init()
        node = rclpy.create_node("abort_test")
        try:
            board = StatusBoard(node)
            ticks, ended = [], []
            node.create_subscription(Tick, names.TICK, lambda m: (ticks.append(m.tick), m.window or ended.append(m)),
                                     TICK_QOS)
            deadline = time.monotonic() + timeout
            while not (ticks and ticks[-1] >= KILL_AT_TICK) and launcher.poll() is None and time.monotonic() < deadline:
                rclpy.spin_once(node, timeout_sec=0.05)
            assert ticks and ticks[-1] >= KILL_AT_TICK, "the flight never reached the tick of the fault"
            assert not ended, "the flight ended before the fault: no abort to survive"
            # the ready events may still wait behind the ticks in this node's queue
            said = [names.RECORDER] + ([] if victim == names.LAUNCHER else [victim])
            deadline = time.monotonic() + 30.0
            while any(board.get(n, READY) is None for n in said) and time.monotonic() < deadline:
                rclpy.spin_once(node, timeout_sec=0.05)
            pid = launcher.pid if victim == names.LAUNCHER else board.get(victim, READY)["pid"]
            os.kill(pid, signal.SIGKILL)
            return board.get(names.RECORDER, READY)["bag"], ticks[-1]
        finally:
            node.destroy_node()
            rclpy.try_shutdown()


@pytest.mark.parametrize("middleware", MIDDLEWARES)
@pytest.mark.parametrize("victim", VICTIMS)
def test_the_bag_survives_a_node_killed_in_flight(tmp_path, victim, middleware):
    (tmp_path / "mission.yaml").write_text(yaml.safe_dump(MISSION))
    (tmp_path / "terrain.yaml").write_text(yaml.safe_dump({"terrain_server": {"ros__parameters": dict(
        TERRAIN, layer_cache_dir=str(tmp_path / "cache"))}}))
    domain = lease_domain()          # a domain no graph holds, given to the launcher (it locks it itself)
    release_domain(domain)
    launcher = subprocess.Popen(
        [sys.executable, "-m", "swarm_bringup.mission", str(tmp_path / "mission.yaml"), "--terrain-config",
         str(tmp_path / "terrain.yaml"), "--planners", "2", "--hosts", "2", "--rmw", middleware, "--domain-id",
         str(domain), "--bags", str(tmp_path / "bags"), "--log-dir", str(tmp_path / "logs"), "--no-report",
         "--no-export", "--timeout", "400"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        bag, tick = watch_and_kill(isolated_ros_env(domain), launcher, victim)
        out = launcher.communicate(timeout=120)[0]
    finally:
        if launcher.poll() is None:
            launcher.kill()
    if victim == names.LAUNCHER:
        # its nodes get SIGTERM as it dies (PR_SET_PDEATHSIG): the recorder closes its bag itself
        deadline = time.monotonic() + 60.0
        while not os.path.exists(os.path.join(bag, "metadata.yaml")) and time.monotonic() < deadline:
            time.sleep(0.2)
    else:
        assert launcher.returncode == EXIT_FAILED, out[-3000:]
        assert "mission: result: " in out or victim == names.RECORDER, out[-3000:]     # the bag's result, told
    recorder_log = (tmp_path / "logs" / "recorder.log").read_text()
    assert "Traceback" not in recorder_log, recorder_log[-3000:]
    assert os.path.exists(os.path.join(bag, "metadata.yaml")) and not needs_reindex(bag), (os.listdir(bag), out[-3000:])
    from mcap.reader import make_reader
    mcap_file = next(f for f in os.listdir(bag) if f.endswith(".mcap"))
    with open(os.path.join(bag, mcap_file), "rb") as handle:
        reader = make_reader(handle)
        assert reader.get_summary() is not None                      # the footer and summary written
        stock = sum(1 for _ in reader.iter_messages())
    rosbags = open_reader(bag)
    counted = sum(c.msgcount for c in rosbags.connections)
    rosbags.close()
    assert stock == counted > 0
    if victim != names.RECORDER:
        from swarm_bringup.report import read_result
        result = read_result(bag)
        assert result is not None, "no result in the bag"
        # stopped early: INCOMPLETE with the reason. A process the flight does not need (the
        # router, the terrain server, a planner) can die while the clock flies on to its end before
        # the launcher stops the graph (a lock-step flight of 12 UAVs takes seconds): then the
        # result is the flight's own; the clock's death never lets it end
        assert result["aborted"] or victim in (names.ROUTER, names.TERRAIN_SERVER, names.planner_name(0)), result
