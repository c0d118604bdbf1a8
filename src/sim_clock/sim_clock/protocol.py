"""The tick/ack protocol's numbers, without ROS: the one home of the step modes (the same
values as swarm_msgs/Tick MODE_*), the ack flags (swarm_msgs/TickAck FLAG_*), which flags
stop an optimistic window, and the step arithmetic. The model's step events use the flag
bits themselves, so a step's events are its ack's flags. test_protocol.py checks every
number against the message definitions."""

from dataclasses import dataclass

from swarm_contracts.schedules import LOCKSTEP, SCHEDULES
from swarm_contracts.schedules import WARP as WARP_SCHEDULE

WARP, SYNC, TURN_SYNC = 0, 1, 2
MODE_NAMES = {WARP: "warp", SYNC: "sync", TURN_SYNC: "turn_sync"}

FLAG_SYNC_REQUESTED = 1     # heading moved more than syncAngle since the last synchronised step
FLAG_WAYPOINT_REACHED = 2   # passed a turn waypoint of the route
FLAG_FINISHED = 4           # passed the last waypoint: removed from the simulation
ALL_FLAGS = FLAG_SYNC_REQUESTED | FLAG_WAYPOINT_REACHED | FLAG_FINISHED
STOP_FLAGS = FLAG_SYNC_REQUESTED | FLAG_WAYPOINT_REACHED   # the schedule cuts an optimistic window there (cuts_window)
# Not a step's flag: an agent that has waited a while for its neighbours' states says so
# (about once a second), so that the clock does not take it for dead with them.
FLAG_WAITING = 128


MAX_WINDOW_STEPS = 1000     # longest optimistic window the clock grants (its max_window is refused above)
DEFAULT_MAX_WINDOW = 60     # the clock's longest window unless its max_window says otherwise
MAX_EPOCHS_AHEAD = 4        # a neighbour's epoch can lead an agent's by the grants not yet delivered


@dataclass(frozen=True)
class SyncTiming:
    """The clock's share of the formation parameters (config/formation.yaml): the one home of
    their defaults, meaning and checks. uav_agent's Formation takes its fields from here, and
    the clock node its parameters."""
    NumInitUavs: int = 100          # UAVs in the swarm
    simTimeInterval: float = 0.5    # s of sim time per step
    syncPeriod: float = 30.0        # s between scheduled synchronisations
    syncDuration: float = 5.0       # s a synchronisation lasts

    TEXT = {"NumInitUavs": "UAVs in the swarm", "simTimeInterval": "seconds of sim time per step",
            "syncPeriod": "seconds between scheduled synchronisations",
            "syncDuration": "seconds a synchronisation lasts"}

    def problems(self) -> list:
        """(field, what is wrong) of every check that fails; empty when the timing is good."""
        out = []
        if self.NumInitUavs < 1:
            out.append(("NumInitUavs", "must be at least 1"))
        if not self.simTimeInterval > 0:
            out.append(("simTimeInterval", "must be positive (seconds)"))
        else:
            if self.syncPeriod < self.simTimeInterval:
                out.append(("syncPeriod", "must be at least one step"))
            if self.syncDuration < self.simTimeInterval:
                out.append(("syncDuration", "must be at least one step"))
        return out


@dataclass(frozen=True)
class Simulation:
    """What of a mission the clock runs (its `simulation:` section, router.mission parses it
    into this): the one home of the defaults of its schedule and duration, for the mission, the
    launcher, the batch engine and the clock node's parameters."""
    schedule: str = WARP_SCHEDULE   # optimistic windows with rollback; lockstep: one step a grant
    duration_s: float = 3600.0      # simulated seconds at most (the run ends sooner when every UAV is done)

    TEXT = {"schedule": f"{' or '.join(SCHEDULES)}: {LOCKSTEP} grants one step at a time, {WARP_SCHEDULE} "
                        "optimistic windows with rollback",
            "duration_s": "simulated seconds at most (the run also ends when every UAV is done)"}
    LONGEST_S = 1e7

    def problems(self) -> list:
        """(field, what is wrong) of every check that fails; empty when it is good."""
        out = []
        if self.schedule not in SCHEDULES:
            out.append(("schedule", f"expected {' or '.join(SCHEDULES)}, got {self.schedule!r}"))
        d = self.duration_s
        if isinstance(d, bool) or not isinstance(d, (int, float)) or not 0 < d < self.LONGEST_S:
            out.append(("duration_s", f"expected seconds > 0, got {d!r}"))
        return out


def neighbour_depth(max_window: int) -> int:
    """The history a neighbour's state reader keeps: every state a step can still need lies
    within two windows of that neighbour's newest (the window it flew ahead, and the same
    again in a rollback's new epoch). Shallow on purpose, whatever the writers keep for the
    recorder: on Fast DDS 2.14 a reader deeper than 5000 samples that joins a writer of the
    same process holding more than 5000 gets only the oldest 5000 and never the newest, so an
    agent subscribing to a neighbour late in a long mission waited for its state for good."""
    return 2 * max_window + 8


def stamp_ns(tick: int, step_s: float) -> int:
    """Sim time of a tick in nanoseconds: every header stamp and bag log time of the mission."""
    return int(round(tick * step_s * 1e9))


def steps(seconds: float, step_s: float) -> int:
    """Whole simulation steps in `seconds` (at least one)."""
    return max(1, int(round(seconds / step_s)))


def ack_flags(events: float) -> int:
    """TickAck flags of a step's events (model.EVENT_*, the same bits)."""
    return int(events) & ALL_FLAGS


def warp_stops(flags):
    """Whether an agent ends its optimistic window after a step with these flags: at any
    event (an int, or an integer array: elementwise)."""
    return flags != 0


def cuts_window(flags):
    """Whether a step with these flags is where the schedule cuts an optimistic window (every
    agent past it rolls back): STOP_FLAGS (an int, or an integer array: elementwise). A
    finished UAV only leaves; the others fly on."""
    return (flags & STOP_FLAGS) != 0


def voided_after(rollbacks) -> dict:
    """epoch -> the tick after which a rollback voided that epoch's states, for rollbacks
    [(to_tick, new epoch)] (swarm_msgs/Rollback: every agent restores its state at to_tick
    and a later epoch begins): the lowest to_tick of the rollbacks to a later epoch. A state
    of (tick, epoch) with tick > voided_after[epoch] is no state of the flight."""
    out = {}
    for to_tick, new_epoch in rollbacks:
        for epoch in range(new_epoch):
            out[epoch] = min(out.get(epoch, to_tick), to_tick)
    return out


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
    silent = [u for u in missing if not heard_within(u, heard_waiting, now, timeout)]
    if silent:
        return silent
    return sorted(missing) if elapsed > 3.0 * timeout else []


def heard_within(uav, heard_waiting, now, timeout) -> bool:
    """Whether `uav` said it waits (FLAG_WAITING) within `timeout` (s) of `now`: an agent the
    clock then declares lost was alive but stuck (UavLost.CAUSE_TIMEOUT), not gone with its
    host (CAUSE_HOST)."""
    return now - heard_waiting.get(uav, float("-inf")) <= timeout
