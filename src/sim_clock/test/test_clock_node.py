"""The sim clock node in its own process, stepped by agents played by this test over real
rclpy: it says it is ready, grants tick after tick as the acks come, publishes /clock, ends
with its summary; an agent that falls silent is lost with its host, one that says it waits
for its neighbours and never acks is lost for a time-out."""
import time

import pytest
import rclpy
from rosgraph_msgs.msg import Clock

from sim_clock.protocol import FLAG_WAITING
from swarm_contracts import names
from swarm_contracts.qos import CLOCK_QOS, EVENT_QOS, TICK_QOS, ack_qos
from swarm_contracts.status import READY, SIMULATION_ENDED, StatusBoard
from swarm_msgs.msg import Tick, TickAck, UavLost
from swarm_processes import NodeProcess, in_ros_env, isolated_ros_env

STEP_S = 0.5


class Agents:
    """UAVs 0..n-1 as the clock sees them: a ready ack each, then an ack of every grant, but
    for those told to stop at a tick: `silent` ones say nothing more, `waiting` ones say they
    wait (FLAG_WAITING) as a live agent whose neighbour's state never came does."""

    def __init__(self, node, n, stop_at=None, silent=(), waiting=()):
        self.node, self.n = node, n
        self.stop_at, self.silent, self.waiting = stop_at, set(silent), set(waiting)
        self.ticks, self.clock, self.lost = [], [], []
        self.pub = node.create_publisher(TickAck, names.ACK, ack_qos(n))
        node.create_subscription(Tick, names.TICK, self.on_tick, TICK_QOS)
        node.create_subscription(Clock, names.CLOCK, self.clock.append, CLOCK_QOS)
        node.create_subscription(UavLost, names.LOST, self.lost.append, EVENT_QOS)
        self.grant = None
        for uav in range(n):
            self.pub.publish(TickAck(uav_id=uav, tick=0, epoch=0))

    def on_tick(self, msg):
        self.ticks.append(msg)
        self.grant = msg
        if msg.window == 0:
            return
        for uav in range(self.n):
            if uav in {m.uav_id for m in self.lost}:
                continue
            if self.stop_at is not None and msg.tick >= self.stop_at and uav in self.silent | self.waiting:
                continue
            self.pub.publish(TickAck(uav_id=uav, tick=msg.tick + msg.window, epoch=msg.epoch))

    def say_waiting(self):
        g = self.grant
        if g is not None and self.stop_at is not None and g.tick >= self.stop_at:
            for uav in self.waiting:
                self.pub.publish(TickAck(uav_id=uav, tick=g.tick, epoch=g.epoch, flags=FLAG_WAITING))


@pytest.fixture
def graph(tmp_path):
    env = isolated_ros_env()
    with in_ros_env(env):
        rclpy.init()
        node = rclpy.create_node("clock_test")
        procs = []

        def start(*params):
            args = ["--ros-args", "-p", f"simTimeInterval:={STEP_S}", "-p", "schedule:=lockstep", *params]
            procs.append(NodeProcess(names.SIM_CLOCK, names.SIM_CLOCK, args, env=env, log_path=str(tmp_path / "clock.log")))
            return procs[-1]
        try:
            yield node, start
        finally:
            node.destroy_node()
            rclpy.try_shutdown()
            for p in procs:
                p.stop()


def run(node, clock, agents, timeout):
    board = StatusBoard(node)
    ready = board.wait_for(names.SIM_CLOCK, READY, 60.0, proc=clock)
    deadline = time.monotonic() + timeout
    last_waiting = 0.0
    while board.get(names.SIM_CLOCK, SIMULATION_ENDED) is None and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
        if time.monotonic() - last_waiting > 0.3:
            agents.say_waiting()
            last_waiting = time.monotonic()
    return ready, board.get(names.SIM_CLOCK, SIMULATION_ENDED)


def test_the_clock_grants_every_step_as_the_acks_come_and_ends_with_its_summary(graph):
    node, start = graph
    agents = Agents(node, 3)
    clock = start("-p", "num_uavs:=3", "-p", "duration_s:=10.0")
    ready, summary = run(node, clock, agents, 60.0)
    assert ready["num_uavs"] == 3 and ready["schedule"] == "lockstep"
    assert summary is not None, clock.log_text()[-2000:]
    assert summary["sim_time_s"] == 10.0 and summary["lost"] == [] and summary["live_at_end"] == 3
    grants = [t.tick for t in agents.ticks if t.window]
    assert grants == list(range(20)), grants              # one step a grant, none skipped or repeated
    assert agents.ticks[-1].window == 0                   # the end
    assert agents.clock and agents.clock[-1].clock.sec == 10


def test_a_silent_agent_is_lost_with_its_host_and_a_waiting_one_for_a_time_out(graph):
    node, start = graph
    agents = Agents(node, 3, stop_at=6, silent=[2], waiting=[1])
    clock = start("-p", "num_uavs:=3", "-p", "duration_s:=8.0", "-p", "ack_timeout_s:=1.0")
    _, summary = run(node, clock, agents, 90.0)
    assert summary is not None, clock.log_text()[-2000:]
    causes = {m.uav_id: m.cause for m in agents.lost}
    assert causes == {2: UavLost.CAUSE_HOST, 1: UavLost.CAUSE_TIMEOUT}, causes
    assert [m.uav_id for m in agents.lost] == [2, 1]      # the silent first; the waiting after 3 timeouts
    assert all(m.tick == 6 for m in agents.lost) and summary["sim_time_s"] == 8.0   # UAV 0 flew on to the end
