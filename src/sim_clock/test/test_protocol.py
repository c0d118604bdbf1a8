"""The protocol's numbers are the messages' numbers (one home: sim_clock/protocol.py)."""
import numpy as np

from sim_clock import protocol
from swarm_msgs.msg import Tick, TickAck, UavState


def test_modes_and_flags_equal_the_message_constants():
    assert (Tick.MODE_WARP, Tick.MODE_SYNC, Tick.MODE_TURN_SYNC) == (
        protocol.WARP, protocol.SYNC, protocol.TURN_SYNC)
    assert (UavState.MODE_WARP, UavState.MODE_SYNC, UavState.MODE_TURN_SYNC) == (
        protocol.WARP, protocol.SYNC, protocol.TURN_SYNC)
    assert (TickAck.FLAG_SYNC_REQUESTED, TickAck.FLAG_WAYPOINT_REACHED, TickAck.FLAG_FINISHED, TickAck.FLAG_WAITING) == (
        protocol.FLAG_SYNC_REQUESTED, protocol.FLAG_WAYPOINT_REACHED, protocol.FLAG_FINISHED, protocol.FLAG_WAITING)
    assert not protocol.FLAG_WAITING & protocol.ALL_FLAGS          # never a step's event


def test_step_arithmetic_and_event_flags():
    assert protocol.steps(30.0, 0.5) == 60 and protocol.steps(0.1, 0.5) == 1
    assert protocol.ack_flags(7.0) == 7 and protocol.ack_flags(8.0) == 0
    assert protocol.warp_stops(protocol.FLAG_FINISHED) and not protocol.warp_stops(0)


def test_an_agent_stops_its_window_at_any_event_but_only_a_turn_or_sync_cuts_it_for_all():
    """One rule for the agent (an int) and the batch engine (an array per step)."""
    flags = np.array([0, protocol.FLAG_SYNC_REQUESTED, protocol.FLAG_WAYPOINT_REACHED, protocol.FLAG_FINISHED])
    assert protocol.warp_stops(flags).tolist() == [False, True, True, True]
    assert protocol.cuts_window(flags).tolist() == [False, True, True, False]
    assert protocol.cuts_window(protocol.FLAG_WAYPOINT_REACHED) and not protocol.cuts_window(protocol.FLAG_FINISHED)


def test_an_agent_heard_waiting_is_not_declared_lost_with_the_dead_it_waits_for():
    # grant at t = 0, ack timeout 10 s; agents 3 and 4 died, 5 waits for them and says so
    heard = {5: 10.5}
    assert protocol.lost_at_timeout([3, 4, 5], heard, 9.0, 0.0, 10.0) == []           # not yet
    assert protocol.lost_at_timeout([3, 4, 5], heard, 11.0, 0.0, 10.0) == [3, 4]
    # 5 fell silent too: lost
    assert protocol.lost_at_timeout([5], heard, 21.0, 0.0, 10.0) == [5]
    # all missing say they wait (for one that acked, then died): all of them after 3 x timeout
    assert protocol.lost_at_timeout([5, 6], {5: 29.5, 6: 29.9}, 29.9, 0.0, 10.0) == []
    assert protocol.lost_at_timeout([5, 6], {5: 30.5, 6: 30.9}, 31.0, 0.0, 10.0) == [5, 6]
    # those were alive, stuck (lost for a time-out); the silent ones went with their host
    assert protocol.heard_within(5, {5: 30.5}, 31.0, 10.0) and not protocol.heard_within(3, heard, 11.0, 10.0)
    assert not protocol.heard_within(5, {5: 10.5}, 21.0, 10.0)


def test_a_rollback_voids_the_earlier_epochs_states_after_its_tick():
    # epoch 0 rolled back to tick 100 (epoch 1 begins), epoch 1 to tick 90 (epoch 2); epoch 2 stands
    voided = protocol.voided_after([(100, 1), (90, 2)])
    assert voided == {0: 90, 1: 90} and 2 not in voided
    assert protocol.voided_after([]) == {}
