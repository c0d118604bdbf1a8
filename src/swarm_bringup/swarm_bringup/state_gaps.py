"""Which UAV states a recording lacks, from the order they arrive in (ROS-free).

Each UAV's state topic has one writer that publishes tick after tick: within an epoch the
ticks come one by one, and a new epoch (a rollback, a lost UAV) starts at the tick after the
clock's first tick of that epoch. A jump forward in that sequence is a state the recorder never
got; `StateGaps` names each such (tick, epoch), so that the recorder can fetch it again from
the writer's latched history and count what stays missing. States of an epoch that was
rolled back are superseded anyway: only the states the final trajectory is made of are wanted.
"""
from dataclasses import dataclass, field

ANY_EPOCH = -1      # a tick wanted whichever epoch brings it (the epoch's start was not known)


@dataclass
class StateGaps:
    last: dict = field(default_factory=dict)          # uav -> (epoch, tick) of its latest state
    wanted: dict = field(default_factory=dict)        # uav -> {tick: epoch or ANY_EPOCH}
    epoch_start: dict = field(default_factory=dict)   # epoch -> its first granted tick
    pending: list = field(default_factory=list)       # epoch switches waiting for that start
    found: int = 0                                    # states found missing, in all
    filled: int = 0                                   # of them, recorded later
    abandoned: int = 0                                # of them, given up on (never recorded)
    finished: set = field(default_factory=set)        # UAVs whose latest state is their last (home, lost)

    def tick(self, tick: int, epoch: int):
        """A clock tick: the first of an epoch fixes where that epoch's states begin."""
        if epoch in self.epoch_start:
            return
        self.epoch_start[epoch] = tick
        waiting, self.pending = self.pending, []
        for switch in waiting:
            self._switch(*switch)

    def observe(self, uav: int, tick: int, epoch: int, last: bool = False) -> bool:
        """A state as it arrived; last: it is the UAV's last (home or lost), none follows. True
        when it was a wanted one (recorded late)."""
        if self._take(uav, tick, epoch):
            return True
        prev = self.last.get(uav)
        if prev is None:
            self._want(uav, range(0, tick), ANY_EPOCH)       # joined late: tick 0 on are wanted
            self._latest(uav, tick, epoch, last)
            return False
        p_epoch, p_tick = prev
        if epoch == p_epoch and tick > p_tick:
            self._want(uav, range(p_tick + 1, tick), epoch)
        elif epoch > p_epoch:
            self._switch(uav, p_epoch, p_tick, epoch, tick)
        else:
            return False                                      # an older epoch's straggler
        self._latest(uav, tick, epoch, last)
        return False

    def unfinished(self, final_tick: int, lost=()) -> list:
        """After the clock's end (its tick of window 0, `final_tick`; the last states are of the
        tick before it): the UAVs whose stream stops short, their latest state neither their last
        nor of the last tick, and not declared `lost`. Their tail is still on its way, or lost; no
        state after it can show that gap."""
        return sorted(u for u, (_, t) in self.last.items()
                      if u not in self.finished and u not in lost and t < final_tick - 1)

    def _latest(self, uav, tick, epoch, last):
        self.last[uav] = (epoch, tick)
        if last:
            self.finished.add(uav)
        else:
            self.finished.discard(uav)

    def fill(self, uav: int, tick: int, epoch: int) -> bool:
        """A state fetched again: True when it is wanted (the caller records it)."""
        return self._take(uav, tick, epoch)

    def abandon(self, uav: int) -> list:
        """Give up on `uav`'s wanted states (its writer no longer has them); their ticks."""
        ticks = sorted(self.wanted.pop(uav, {}))
        self.abandoned += len(ticks)
        return ticks

    def missing(self, uav=None) -> int:
        if uav is not None:
            return len(self.wanted.get(uav, ()))
        return sum(len(w) for w in self.wanted.values())

    def uavs_missing(self):
        return sorted(u for u, w in self.wanted.items() if w)

    def _switch(self, uav, p_epoch, p_tick, epoch, tick):
        """From (p_epoch, p_tick) straight to (epoch, tick): the new epoch's states begin after
        its start tick; the old one's, up to that start, are still the trajectory's."""
        start = self.epoch_start.get(epoch)
        if start is None:
            self.pending.append((uav, p_epoch, p_tick, epoch, tick))
            return
        old = p_epoch if epoch == p_epoch + 1 else ANY_EPOCH
        self._want(uav, range(p_tick + 1, min(start, tick - 1) + 1), old)
        self._want(uav, range(start + 1, tick), epoch)

    def _want(self, uav, ticks, epoch):
        if not ticks:
            return
        w = self.wanted.setdefault(uav, {})
        for t in ticks:
            if t not in w:
                w[t] = epoch
                self.found += 1

    def _take(self, uav, tick, epoch) -> bool:
        w = self.wanted.get(uav)
        if not w or tick not in w or w[tick] not in (epoch, ANY_EPOCH):
            return False
        del w[tick]
        self.filled += 1
        return True
