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
