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

from .protocol import (FLAG_FINISHED, FLAG_SYNC_REQUESTED, FLAG_WAYPOINT_REACHED,  # noqa: F401
                       MODE_NAMES, STOP_FLAGS, SYNC, TURN_SYNC, WARP)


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
    max_window: int = 1000
    tick: int = 0
    epoch: int = 0
    sync_until: int = 0
    turns: dict = field(default_factory=dict)       # uav -> turn waypoints passed
    subswarm: dict = field(default_factory=dict)    # uav -> sub-swarm
    live: set = field(default_factory=set)
    rollbacks: int = 0
    steps_per_mode: dict = field(default_factory=lambda: {WARP: 0, SYNC: 0, TURN_SYNC: 0})
    _pending_removed: list = field(default_factory=list)
    _grant: Grant = None

    def add_agent(self, uav: int, subswarm: int, turns: int = 0):
        self.live.add(uav)
        self.subswarm[uav] = subswarm
        self.turns[uav] = turns

    def remove(self, uav: int):
        """Remove a UAV (finished, or declared lost by the clock)."""
        if uav in self.live:
            self.live.discard(uav)
            self._pending_removed.append(uav)

    def turn_in_progress(self) -> bool:
        low, high = {}, {}
        for uav in self.live:
            s, t = self.subswarm[uav], self.turns[uav]
            low[s] = min(low.get(s, t), t)
            high[s] = max(high.get(s, t), t)
        return any(high[s] > low[s] for s in low)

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
        """Take every live agent's ack of the current grant; decide where the swarm stands."""
        g = self._grant
        end = g.tick + g.window
        stops = [a.reached for a in acks.values() if a.flags & STOP_FLAGS]
        next_tick = min(stops) if stops else end
        rollback = any(a.reached > next_tick for a in acks.values())
        if rollback:
            self.epoch += 1
            self.rollbacks += 1
        self.steps_per_mode[g.mode] += next_tick - g.tick
        for uav, a in sorted(acks.items()):
            if a.reached != next_tick:
                continue                     # an agent past next_tick is rolled back
            if a.flags & FLAG_SYNC_REQUESTED:
                self.sync_until = max(self.sync_until, next_tick + self.sync_duration_steps)
            self.turns[uav] = a.turns
        removed = []
        for uav, a in sorted(acks.items()):
            if a.flags & FLAG_FINISHED and a.reached <= next_tick:
                self.remove(uav)
                removed.append(uav)
        self.tick = next_tick
        return Outcome(next_tick, rollback, removed)
