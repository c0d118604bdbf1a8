"""The tick/ack protocol's numbers, without ROS: the one home of the step modes (the same
values as swarm_msgs/Tick MODE_*), the ack flags (swarm_msgs/TickAck FLAG_*), which flags
stop an optimistic window, and the step arithmetic. The model's step events use the flag
bits themselves, so a step's events are its ack's flags. test_protocol.py checks every
number against the message definitions."""

WARP, SYNC, TURN_SYNC = 0, 1, 2
MODE_NAMES = {WARP: "warp", SYNC: "sync", TURN_SYNC: "turn_sync"}

FLAG_SYNC_REQUESTED = 1     # heading moved more than syncAngle since the last synchronised step
FLAG_WAYPOINT_REACHED = 2   # passed a turn waypoint of the route
FLAG_FINISHED = 4           # passed the last waypoint: removed from the simulation
ALL_FLAGS = FLAG_SYNC_REQUESTED | FLAG_WAYPOINT_REACHED | FLAG_FINISHED
STOP_FLAGS = FLAG_SYNC_REQUESTED | FLAG_WAYPOINT_REACHED   # an agent stops its window there
# Not a step's flag: an agent that has waited a while for its neighbours' states says so
# (about once a second), so that the clock does not take it for dead with them.
FLAG_WAITING = 128


MAX_WINDOW_STEPS = 1000     # longest optimistic window the clock grants (its max_window is refused above)
MAX_EPOCHS_AHEAD = 4        # a neighbour's epoch can lead an agent's by the grants not yet delivered


def steps(seconds: float, step_s: float) -> int:
    """Whole simulation steps in `seconds` (at least one)."""
    return max(1, int(round(seconds / step_s)))


def ack_flags(events: float) -> int:
    """TickAck flags of a step's events (model.EVENT_*, the same bits)."""
    return int(events) & ALL_FLAGS


def warp_stops(flags: int) -> bool:
    """Whether an agent ends its optimistic window after a step with these flags."""
    return bool(flags)


def lost_at_timeout(missing, heard_waiting, now, grant_started, timeout):
    """The agents to declare lost among those `missing` from a grant's acks: once `timeout`
    (s) has passed since the grant, those not heard waiting (FLAG_WAITING; heard_waiting maps
    an agent to when) within `timeout`. A live agent whose neighbour died waits for that
    neighbour's state and says so; only the dead fall silent. If every missing agent says it
    waits (for one that acked and then died before its last state got out), all of them after
    3 x timeout: a swarm stalled for good is worse than a wrong loss."""
    elapsed = now - grant_started
    if elapsed <= timeout:
        return []
    silent = [u for u in missing if now - heard_waiting.get(u, float("-inf")) > timeout]
    if silent:
        return silent
    return sorted(missing) if elapsed > 3.0 * timeout else []
