"""The planner pool's dispatch policy as a plain state machine, without ROS (thesis figures
3.17 and 3.18): one goal in flight per planner, the next job to whichever planner is free
first, a goal that is rejected, comes back busy, times out, or whose planner leaves goes
back to the front of the queue, and a planner that would idle while the requested jobs
finish gets a prefetch job. pool.py only wires it to the action clients."""
import math
from dataclasses import dataclass, field
from enum import Enum


class Outcome(Enum):
    SOLVED = "solved"           # the result is the job's answer
    BUSY = "busy"               # the planner was busy: send the job elsewhere
    BAD_GOAL = "bad_goal"       # the goal itself cannot be planned: re-sending cannot help
    LOST = "lost"               # no answer (the planner died, cancelled, or the goal vanished)


@dataclass
class Slot:
    """One planner as the dispatcher sees it."""
    name: str
    job: object = None          # key of the job in flight
    sent_at: float = 0.0
    accepted: bool = False
    alive: bool = True
    done: int = 0


@dataclass
class Stats:
    dispatched: int = 0
    solved: int = 0
    redispatched: int = 0
    failed: int = 0
    prefetched: int = 0
    per_planner: dict = field(default_factory=dict)


class Dispatcher:
    """One solve: `jobs` (keys) over the pool's planners `slots` (name -> Slot, kept by the
    pool across solves); prefetch() -> a speculative key or None."""

    def __init__(self, jobs, slots, goal_timeout, prefetch=None, stats=None):
        self.slots = slots
        self.requested = set(jobs)
        self.queue = list(jobs)
        self.goal_timeout = goal_timeout
        self.prefetch = prefetch
        self.results, self.errors = {}, {}
        self.extra = []             # prefetched keys, in order
        self.stats = stats if stats is not None else Stats()

    @property
    def done(self) -> bool:
        return not self.queue and not self.in_flight()

    def in_flight(self) -> int:
        return sum(s.job is not None for s in self.slots.values())

    def assignments(self, ready, now):
        """(planner name, key) pairs to send now; `ready(name)` says whether its action server
        is up. Queued jobs first; prefetch only while requested jobs are still being solved,
        so prefetch never delays the result."""
        out = []
        for slot in self.slots.values():
            if not (slot.alive and slot.job is None and ready(slot.name)):
                continue
            if self.queue:
                key = self.queue.pop(0)
            elif self.prefetch is not None and any(s.job in self.requested for s in self.slots.values()):
                key = self.prefetch()
                if key is None:
                    continue
                self.extra.append(key)
                self.stats.prefetched += 1
            else:
                continue
            slot.job, slot.sent_at, slot.accepted = key, now, False
            self.stats.dispatched += 1
            out.append((slot.name, key))
        return out

    def current(self, name, key) -> bool:
        """Whether `key` is still the job of planner `name` (else a late callback)."""
        slot = self.slots.get(name)
        return slot is not None and slot.job == key

    def progressed(self, name, key, now):
        """Feedback on `key` from planner `name`: it is working, so its time-out starts again
        (a batch's time-out is then per triplet, not per batch)."""
        if self.current(name, key):
            self.slots[name].sent_at = now

    def accepted(self, name, key):
        if self.current(name, key):
            self.slots[name].accepted = True

    def rejected(self, name, key):
        if self.current(name, key):
            self._requeue(self.slots[name])

    def finished(self, name, key, outcome: Outcome, payload=None):
        """A goal's end: payload is the result (SOLVED) or the message (BAD_GOAL)."""
        if not self.current(name, key):
            return
        slot = self.slots[name]
        if outcome is Outcome.SOLVED:
            slot.job = None
            self.results[key] = payload
            slot.done += 1
            self.stats.solved += 1
            self.stats.per_planner[name] = slot.done
        elif outcome is Outcome.BAD_GOAL:
            slot.job = None
            self.errors[key] = payload
            self.stats.failed += 1
        else:
            self._requeue(slot)

    def reap(self, ready, now):
        """Re-queue the jobs of planners that left (`ready` false or announced shutdown) or
        timed out; a planner that timed out on an accepted goal is hung and gets no more work.
        Returns (name, key, 'left' | 'timed out') for each."""
        out = []
        for slot in self.slots.values():
            if slot.job is None:
                continue
            gone = not slot.alive or not ready(slot.name)
            late = now - slot.sent_at > self.goal_timeout
            if gone or late:
                out.append((slot.name, slot.job, "left" if gone else "timed out"))
                if late and not gone and slot.accepted:
                    slot.alive = False
                self._requeue(slot)
        return out

    def _requeue(self, slot):
        self.queue.insert(0, slot.job)
        slot.job = None
        slot.accepted = False
        self.stats.redispatched += 1


def guided_batches(keys, planners, max_batch):
    """Split `keys` into batches that shrink towards the end (guided self-scheduling): each
    takes 1/(2 x planners) of what is left, at most `max_batch` and at least one, so the
    round trip is paid once per batch while no planner idles long on another's last one."""
    batches, rest = [], list(keys)
    while rest:
        size = max(1, min(max_batch, math.ceil(len(rest) / (2 * max(1, planners)))))
        batches.append(tuple(rest[:size]))
        rest = rest[size:]
    return batches
