"""The synchronisation schedule of the swarm (3.5.2 modes, 4.3.2 swarmSync / turnSync /
swarmUnSync, table 4.1), without ROS. The clock node and the batch engine both run it, so
the mode of every step is decided by one rule:

- TURN_SYNC while some sub-swarm has members on both sides of a turn waypoint (from the first
  member reaching it until the last clears it); neighbourhoods stay fixed;
- SYNC for syncDuration after a scheduled sync (every syncPeriod, from t = 0) or after an
  agent asks for one (heading change above syncAngle since its last synchronised step);
- WARP otherwise: rule 3 only, no communication.

Conservative ("lockstep") grants one step at a time. Optimistic ("warp") grants WARP windows
of several steps up to the next scheduled sync; an agent that meets an event inside the
window stops there, and when the earliest event lies before the window's end every agent
that went past it rolls back to it (new epoch). Both give the same step modes, so the same
trajectories.
"""
from dataclasses import dataclass, field

import numpy as np

from .protocol import (  # noqa: F401
    FLAG_FINISHED,
    FLAG_SYNC_REQUESTED,
    FLAG_WAYPOINT_REACHED,
    MAX_WINDOW_STEPS,
    MODE_NAMES,
    STOP_FLAGS,
    SYNC,
    TURN_SYNC,
    WARP,
    cuts_window,
)


@dataclass
class Grant:
    tick: int               # first step granted (states at `tick` -> `tick + 1`)
    mode: int
    window: int             # steps granted
    epoch: int
    removed: list           # UAVs removed since the previous grant


@dataclass
class Ack:
    reached: int            # tick of the agent's state after its last step in the window
    flags: int              # FLAG_* raised at `reached`
    turns: int              # turn waypoints passed at `reached`


@dataclass
class Outcome:
    next_tick: int
    rollback: bool          # agents past next_tick must restore their state at next_tick
    removed: list           # UAVs removed (finished) at or before next_tick


@dataclass
class Schedule:
    sync_period_steps: int
    sync_duration_steps: int
    end_tick: int                       # the simulation stops at this tick
    optimistic: bool = False            # warp windows with rollback, else lock-step
    max_window: int = MAX_WINDOW_STEPS
    tick: int = 0
    epoch: int = 0
    sync_until: int = 0
    turns: np.ndarray = None        # turn waypoints passed, by UAV id
    subswarm: np.ndarray = None     # sub-swarm, by UAV id
    live: set = field(default_factory=set)
    rollbacks: int = 0
    steps_per_mode: dict = field(default_factory=lambda: {WARP: 0, SYNC: 0, TURN_SYNC: 0})
    _live: np.ndarray = None        # live, by UAV id (the set's mask, for the array rules)
    _pending_removed: list = field(default_factory=list)
    _grant: Grant = None

    def add_agent(self, uav: int, subswarm: int, turns: int = 0):
        if self.turns is None or uav >= len(self.turns):
            self._grow(max(uav + 1, 2 * (0 if self.turns is None else len(self.turns))))
        self.live.add(uav)
        self._live[uav] = True
        self.subswarm[uav] = subswarm
        self.turns[uav] = turns

    def add_agents(self, subswarm):
        """UAVs 0 .. len(subswarm) - 1, all at their first waypoint (the batch engine)."""
        count = len(subswarm)
        self._grow(count)
        self.live.update(range(count))
        self._live[:count] = True
        self.subswarm[:count] = subswarm
        self.turns[:count] = 0

    def _grow(self, size):
        old = 0 if self.turns is None else len(self.turns)
        if size <= old:
            return
        for name, dtype in (("turns", np.int64), ("subswarm", np.int64), ("_live", np.bool_)):
            grown = np.zeros(size, dtype=dtype)
            if old:
                grown[:old] = getattr(self, name)
            setattr(self, name, grown)

    def remove(self, uav: int):
        """Remove a UAV (finished, or declared lost by the clock)."""
        if uav in self.live:
            self.live.discard(uav)
            self._live[uav] = False
            self._pending_removed.append(uav)

    def turn_in_progress(self) -> bool:
        """Whether some sub-swarm's live members have passed different numbers of turns."""
        if not self.live:
            return False
        live = np.flatnonzero(self._live)
        sub, turns = self.subswarm[live], self.turns[live]
        low = np.full(int(sub.max()) + 1, np.iinfo(np.int64).max)
        high = np.full(len(low), np.iinfo(np.int64).min)
        np.minimum.at(low, sub, turns)
        np.maximum.at(high, sub, turns)
        return bool((high > low).any())

    @property
    def done(self) -> bool:
        return self.tick >= self.end_tick or not self.live

    def grant(self) -> Grant:
        """The next tick to hand to the agents."""
        tick = self.tick
        if tick % self.sync_period_steps == 0:
            self.sync_until = max(self.sync_until, tick + self.sync_duration_steps)
        if self.turn_in_progress():
            mode = TURN_SYNC
        elif tick < self.sync_until:
            mode = SYNC
        else:
            mode = WARP
        window = 1
        if mode == WARP and self.optimistic:
            next_periodic = (tick // self.sync_period_steps + 1) * self.sync_period_steps
            window = max(1, min(self.max_window, next_periodic - tick, self.end_tick - tick))
        removed, self._pending_removed = self._pending_removed, []
        self._grant = Grant(tick, mode, window, self.epoch, removed)
        return self._grant

    def regrant(self) -> Grant:
        """The current grant again, in a new epoch, with the UAVs removed since (lost agents):
        every agent restarts that step without them, so none waits for a dead neighbour."""
        g = self._grant
        self.epoch += 1
        removed, self._pending_removed = self._pending_removed, []
        self._grant = Grant(g.tick, g.mode, g.window, self.epoch, removed)
        return self._grant

    def complete(self, acks: dict) -> Outcome:
        """Take every live agent's ack of the current grant (uav -> Ack); decide where the
        swarm stands."""
        uavs = sorted(acks)
        return self.complete_arrays(np.array(uavs, dtype=np.int64),
                                    np.array([acks[u].reached for u in uavs], dtype=np.int64),
                                    np.array([acks[u].flags for u in uavs], dtype=np.int64),
                                    np.array([acks[u].turns for u in uavs], dtype=np.int64))

    def complete_arrays(self, uavs, reached, flags, turns) -> Outcome:
        """complete() with the acks as arrays, one entry per acking UAV in ascending id order
        (the batch engine: no object per UAV and step)."""
        g = self._grant
        stopping = cuts_window(flags)
        next_tick = int(reached[stopping].min()) if stopping.any() else g.tick + g.window
        rollback = bool((reached > next_tick).any())
        if rollback:
            self.epoch += 1
            self.rollbacks += 1
        self.steps_per_mode[g.mode] += next_tick - g.tick
        at = reached == next_tick            # an agent past next_tick is rolled back
        if (flags[at] & FLAG_SYNC_REQUESTED).any():
            self.sync_until = max(self.sync_until, next_tick + self.sync_duration_steps)
        self.turns[uavs[at]] = turns[at]
        finished = uavs[((flags & FLAG_FINISHED) != 0) & (reached <= next_tick)]
        removed = [int(u) for u in finished]
        for uav in removed:
            self.remove(uav)
        self.tick = next_tick
        return Outcome(next_tick, rollback, removed)
