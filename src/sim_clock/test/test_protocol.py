"""The protocol's numbers are the messages' numbers (one home: sim_clock/protocol.py)."""
from sim_clock import protocol
from swarm_msgs.msg import Tick, TickAck, UavState


def test_modes_and_flags_equal_the_message_constants():
    assert (Tick.MODE_WARP, Tick.MODE_SYNC, Tick.MODE_TURN_SYNC) == (
        protocol.WARP, protocol.SYNC, protocol.TURN_SYNC)
    assert (UavState.MODE_WARP, UavState.MODE_SYNC, UavState.MODE_TURN_SYNC) == (
        protocol.WARP, protocol.SYNC, protocol.TURN_SYNC)
    assert (TickAck.FLAG_SYNC_REQUESTED, TickAck.FLAG_WAYPOINT_REACHED, TickAck.FLAG_FINISHED) == (
        protocol.FLAG_SYNC_REQUESTED, protocol.FLAG_WAYPOINT_REACHED, protocol.FLAG_FINISHED)


def test_step_arithmetic_and_event_flags():
    assert protocol.steps(30.0, 0.5) == 60 and protocol.steps(0.1, 0.5) == 1
    assert protocol.ack_flags(7.0) == 7 and protocol.ack_flags(8.0) == 0
    assert protocol.warp_stops(protocol.FLAG_FINISHED) and not protocol.warp_stops(0)
