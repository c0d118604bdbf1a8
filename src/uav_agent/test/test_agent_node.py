"""Agent nodes on real rclpy, two in one process as an agent host holds them: a neighbour
subscribed to late in a long mission delivers its newest state.

The liveness bug of issue 41: the launcher's agents keep every state of the run in their
writers' history (the recorder's refetch), and their neighbour readers were as deep. On Fast
DDS 2.14 such a reader, created when the neighbour's writer in the same process already held
more than 5000 states, took only the oldest 5000 and never the newest: the step waited for a
state that never came, subscribing anew every 2 s, until the clock declared the live UAV lost."""
import time

import pytest
import rclpy
from rclpy.experimental import EventsExecutor

from sim_clock.protocol import DEFAULT_MAX_WINDOW, neighbour_depth
from swarm_processes import in_ros_env, isolated_ros_env, release_domain
from uav_agent.agent import AgentCore
from uav_agent.agent_node import AgentNode
from uav_agent.formation import Formation
from uav_agent.ros_io import neighbour_state
from uav_agent.scenarios import thesis_routes
from uav_agent.swarm import build_swarm

WRITER_DEPTH = 12_064           # the launcher's history for a 6000 s mission at 0.5 s a step
PUBLISHED = 6_000               # states the neighbour wrote before it was subscribed to


@pytest.fixture
def context():
    env = isolated_ros_env()
    with in_ros_env(env):
        ctx = rclpy.Context()
        rclpy.init(context=ctx)
        try:
            yield ctx
        finally:
            rclpy.try_shutdown(context=ctx)
            release_domain(env)


def test_a_late_neighbour_subscription_gets_the_newest_state(context):
    setup = build_swarm(Formation(NumInitUavs=10), thesis_routes(trunk_m=500.0, leg_m=700.0, legs=2))
    writer = AgentNode(AgentCore(1, setup, neighbour_state), WRITER_DEPTH, setup.num_uavs, context=context)
    reader = AgentNode(AgentCore(0, setup, neighbour_state), WRITER_DEPTH, setup.num_uavs, context=context)
    executor = EventsExecutor(context=context)
    for node in (writer, reader):
        executor.add_node(node)
    try:
        published = writer.core.current()
        for tick in range(1, PUBLISHED + 1):       # the neighbour's states of a long flight
            published.tick = tick
            writer._publish(published)
        # the reader's step is at the neighbour's newest tick: older states are stale to it
        reader.core.floor = PUBLISHED
        reader._subscribe(1)
        deadline = time.monotonic() + 10.0
        while (1, PUBLISHED) not in reader.core.inbox and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        kept = sorted(t for u, t in reader.core.inbox if u == 1)
        assert (1, PUBLISHED) in reader.core.inbox, (
            f"the neighbour's newest state (tick {PUBLISHED}) never came; the reader kept ticks "
            f"{kept[:1]}..{kept[-1:]} and dropped {reader.core.stale} as stale")
        # the reader keeps what a step can need, not the writer's whole run
        assert reader.neighbour_depth == neighbour_depth(DEFAULT_MAX_WINDOW) < 5000
    finally:
        executor.shutdown()
        for node in (writer, reader):
            node.destroy_node()
