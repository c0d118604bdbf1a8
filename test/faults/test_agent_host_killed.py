"""Fault: an agent host killed (SIGKILL) mid-mission. The sim clock declares its UAVs lost
within its ack timeout, the rest of the swarm flies on (removeUAV semantics: they drop the
lost from their neighbourhoods), the loss is in the bag, and the simulation completes."""
import os
import time

import yaml

from swarm_bringup.bag import open_reader
from swarm_contracts import names
from swarm_contracts.status import BAG_CLOSED, READY, SIMULATION_ENDED, StatusBoard
from swarm_processes import NodeProcess, crash_safe_env, in_ros_env, isolated_ros_env
from uav_agent.scenarios import thesis_routes

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
FORMATION = os.path.join(ROOT, "config", "formation.yaml")


KILL_AT_TICK = 40            # 20 s of sim time: after the split, long before the end (800)


class TickWatch:
    """Follows /swarm/tick from before the clock ticks (a simulation may now run its 400 s
    in a few seconds: a watcher matched after the start would miss it), /swarm/lost and what
    the processes say (/process_status)."""

    def __init__(self, env):
        import rclpy

        from swarm_contracts.qos import EVENT_QOS, TICK_QOS
        from swarm_msgs.msg import Tick, UavLost
        self.rclpy, self.seen, self.lost = rclpy, [], []
        self.env = in_ros_env(env)
        self.env.__enter__()
        rclpy.init()
        self.node = rclpy.create_node("fault_injector")
        self.node.create_subscription(Tick, names.TICK, lambda m: self.seen.append(m.tick), TICK_QOS)
        self.node.create_subscription(UavLost, names.LOST, self.lost.append, EVENT_QOS)
        self.board = StatusBoard(self.node)

    def spin_until(self, done, timeout):
        """Whether done() held within `timeout` wall seconds."""
        deadline = time.monotonic() + timeout
        while not done() and time.monotonic() < deadline:
            self.rclpy.spin_once(self.node, timeout_sec=0.05)
        return done()

    def wait_for(self, tick, timeout):
        """Whether /swarm/tick reached `tick` within `timeout` wall seconds."""
        deadline = time.monotonic() + timeout
        while not (self.seen and self.seen[-1] >= tick) and time.monotonic() < deadline:
            self.rclpy.spin_once(self.node, timeout_sec=0.005)
        return bool(self.seen) and self.seen[-1] >= tick

    def wait_for_clock(self, timeout):
        """Whether the clock's /swarm/tick publisher was discovered within `timeout` wall s
        (then no tick it sends is missed: start the agents, which it waits for, after)."""
        deadline = time.monotonic() + timeout
        while self.node.count_publishers(names.TICK) == 0 and time.monotonic() < deadline:
            self.rclpy.spin_once(self.node, timeout_sec=0.05)
        return self.node.count_publishers(names.TICK) > 0

    def close(self):
        self.node.destroy_node()
        self.rclpy.try_shutdown()
        self.env.__exit__(None, None, None)


def test_killed_agent_host_is_declared_lost_and_the_swarm_goes_on(tmp_path):
    routes = thesis_routes(trunk_m=400.0, leg_m=900.0, legs=8)
    (tmp_path / "routes.yaml").write_text(yaml.safe_dump({"routes": [
        {"waypoints": r.tolist(), "num_uavs": n} for r, n in zip(routes, [8, 3, 3, 3, 3])]}))
    probe_env = isolated_ros_env()
    env = crash_safe_env(probe_env, ROOT)          # a host is SIGKILLed: no shared memory
    common = ["--ros-args", "--params-file", FORMATION, "-p", "NumInitUavs:=20"]
    recorder = NodeProcess("swarm_bringup", names.RECORDER, [
        "--ros-args", "-p", f"output_dir:={tmp_path}", "-p", "bag_name:=lost"], env=env,
        log_path=str(tmp_path / "recorder.log"))
    watch = TickWatch(probe_env)
    watch.board.wait_for(names.RECORDER, READY, 30.0, proc=recorder)
    clock = NodeProcess(names.SIM_CLOCK, names.SIM_CLOCK, common + [
        "-p", "num_uavs:=20", "-p", "duration_s:=400.0", "-p", "schedule:=warp",
        "-p", "ack_timeout_s:=3.0"], env=env, log_path=str(tmp_path / "clock.log"))
    hosts = []
    try:
        # the watcher must see the clock before the agents exist: the run is over in seconds
        assert watch.wait_for_clock(60.0), clock.log_text()[-2000:]
        hosts += [NodeProcess("uav_agent", names.AGENT_HOST, common + [
            "-r", f"__node:={names.agent_host_name(k)}", "-p", f"routes_file:={tmp_path / 'routes.yaml'}",
            "-p", "terrain_service:=''", "-p", f"first_uav:={10 * k}", "-p", "num_agents:=10"],
            env=env, log_path=str(tmp_path / f"host_{k}.log")) for k in range(2)]
        # inject on the simulation's own progress (a tick), never after a wall-clock sleep
        assert watch.wait_for(KILL_AT_TICK, 180.0), clock.log_text()[-2000:]
        killed_at = time.monotonic()
        hosts[1].kill()
        assert watch.board.get(names.SIM_CLOCK, SIMULATION_ENDED) is None, "the run ended before the fault"
        assert watch.spin_until(lambda: watch.lost, 30.0), clock.log_text()[-2000:]
        declared_after = time.monotonic() - killed_at
        clock.proc.wait(timeout=180)
        assert clock.proc.returncode == 0, clock.log_text()[-3000:]
        hosts[0].proc.wait(timeout=30)
        summary = watch.board.wait_for(names.SIM_CLOCK, SIMULATION_ENDED, 30.0)
        watch.board.wait_for(names.RECORDER, BAG_CLOSED, 30.0, proc=recorder)
        watch.spin_until(lambda: len(watch.lost) >= 10, 10.0)
    finally:
        watch.close()
        for p in [recorder, clock] + hosts:
            p.stop()
    assert sorted(summary["lost"]) == list(range(10, 20))
    from swarm_msgs.msg import UavLost
    assert {m.cause for m in watch.lost} == {UavLost.CAUSE_HOST}    # silent: gone with their host, not stuck
    assert declared_after < 3.0 + 5.0                   # the ack timeout plus slack
    assert summary["sim_time_s"] > 60.0
    reader = open_reader(str(tmp_path / "lost"))
    lost = [c for c in reader.connections if c.topic == names.LOST]
    states = [c for c in reader.connections if c.topic == names.state_topic(0)]
    assert sum(c.msgcount for c in lost) == 10
    ticks = max(int(data[4 + 24]) | int(data[4 + 25]) << 8 for _, _, data in reader.messages(connections=states))
    reader.close()
    assert ticks * 0.5 > 60.0                           # a survivor flew on well past the loss
