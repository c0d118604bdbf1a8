"""The consensus-based bundle algorithm (CBBA; Choi, Brunet & How 2009) among the sub-swarms'
leads, no ROS: each lead builds a bundle of open targets greedily by marginal score within
its capacity and reach (phase 1), tells its neighbours its winning bids, winners and
timestamps, and resolves conflicts by the rules of the paper's table 1 (phase 2), until no
target is claimed by two leads. With diminishing marginal gains (enforced here by bid
warping: a bid is never above the bid before it in the bundle) the leads agree on a
conflict-free allocation within (targets x network diameter) rounds.

Scores: a route's score is the value its targets bring less a tiny cost per metre of its
estimated length (value first, then the shortest way: the central re-planner's order), so a
bid is a target's value less what its insertion costs. Partial replanning (CBBA-PR): the
targets a lead already flies toward when the auction starts stay its own (`frozen`) and are
not auctioned. A lead whose messages stop (its sub-swarm gone, or cut off) is dropped after
`silence_rounds` without news of it: its bids are reset. Messages are event-driven: a lead
sends when what it knows changed, and at least every `heartbeat_rounds` (so that a lost
message is made good and the silence of the gone is told from quiet)."""
import math
from dataclasses import dataclass, field

import numpy as np

NONE = -1                     # no winner
COST_WEIGHT = 1e-6            # value units per metre: any target outweighs any detour (value first)


@dataclass(frozen=True)
class Bidder:
    """What a lead knows of its own sub-swarm."""
    agent: int                # its sub-swarm id
    start: tuple              # (x, y): where its reference is when the auction starts
    depot: tuple              # (x, y): where it returns
    capacity: int             # demand it can still serve
    reach_m: float            # metres it can still fly (endurance x cruise / stretch; inf: no limit)
    must_return: bool = True
    turn_m: float = 0.0       # metres a full turn-around costs (its formation's turn radius x pi)


@dataclass
class Tasks:
    """The open targets as every lead sees them (ids: the mission's target ids)."""
    ids: np.ndarray           # (n,)
    xy: np.ndarray            # (n, 2)
    value: np.ndarray         # (n,)
    demand: np.ndarray        # (n,)


def route_length(bidder: Bidder, xy, order) -> float:
    """Metres of start -> the targets in order -> the depot (when it must return)."""
    points = [bidder.start] + [tuple(xy[j]) for j in order] + ([bidder.depot] if bidder.must_return else [])
    return float(sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(points, points[1:])))


def route_score(bidder: Bidder, tasks: Tasks, order) -> float:
    return float(sum(tasks.value[j] for j in order)) - COST_WEIGHT * route_length(bidder, tasks.xy, order)


@dataclass
class Lead:
    """One lead's CBBA state over the tasks (indices into Tasks)."""
    bidder: Bidder
    tasks: Tasks
    agents: tuple                               # every lead it bids against, itself included
    frozen: tuple = ()                          # task indices it keeps without auction (CBBA-PR)
    eligible: set = None                        # task indices it knows to be open (None: all); grows as it learns
    silence_rounds: int = None                  # default: news_rounds and a heartbeat more
    heartbeat_rounds: int = 10
    repeat_rounds: int = 0                      # rounds a change is sent again (0: once)
    wait_for_news: bool = True                  # settled only with fresh news of every lead (False: its
                                                # claims came before the auction, see claim_prior)
    bundle: list = field(default_factory=list)  # task indices in the order added
    path: list = field(default_factory=list)    # the same in flying order
    y: np.ndarray = None                        # winning bids it knows
    z: np.ndarray = None                        # their winners (agent ids, NONE)
    s: dict = field(default_factory=dict)       # agent -> round of the latest news of it
    dropped: set = field(default_factory=set)   # leads dropped for their silence: their bids count for nothing
    round: int = 0
    unchanged: int = 0                          # rounds since its y, z or bundle last changed
    last_sent: int = -10 ** 9
    dirty: bool = True                          # changed since its last message
    log: list = field(default_factory=list)     # what each round took in: (round, sender) of every message

    def __post_init__(self):
        if self.silence_rounds is None:
            self.silence_rounds = self.news_rounds + self.heartbeat_rounds
        n = len(self.tasks.ids)
        self.y = np.zeros(n) if self.y is None else self.y
        self.z = np.full(n, NONE, dtype=np.int64) if self.z is None else self.z
        for j in self.frozen:
            self.y[j], self.z[j] = math.inf, self.bidder.agent
        self.bundle, self.path = list(self.frozen), list(self.frozen)
        self.s = {a: (0 if a == self.bidder.agent else -1) for a in self.agents}

    # --- phase 1 ------------------------------------------------------------------------------
    def _best_insertion(self, j):
        """(marginal score, position) of inserting task j into the path, or (-inf, -1) when
        capacity or reach forbid it. The frozen prefix keeps its place."""
        b, t = self.bidder, self.tasks
        if sum(int(t.demand[k]) for k in self.path) + int(t.demand[j]) > b.capacity:
            return -math.inf, -1
        base = route_score(b, t, self.path)
        best, at = -math.inf, -1
        for pos in range(len(self.frozen), len(self.path) + 1):
            order = self.path[:pos] + [j] + self.path[pos:]
            if route_length(b, t.xy, order) > b.reach_m:
                continue
            gain = route_score(b, t, order) - base
            if gain > best:
                best, at = gain, pos
        return best, at

    def build(self):
        """Phase 1: add the best-scoring targets it can outbid while capacity and reach last."""
        changed = False
        while True:
            cap = min((self.y[k] for k in self.bundle if k not in self.frozen), default=math.inf)
            best = (-math.inf, -1, -1)
            for j in range(len(self.tasks.ids)):
                if j in self.bundle or (self.eligible is not None and j not in self.eligible):
                    continue
                gain, pos = self._best_insertion(j)
                bid = min(gain, cap)                    # bid warping: diminishing marginal gains
                if bid <= 0.0 or not self._outbids(bid, j):
                    continue
                if bid > best[0] + 1e-12:
                    best = (bid, j, pos)
            bid, j, pos = best
            if j < 0:
                break
            self.bundle.append(j)
            self.path.insert(pos, j)
            self.y[j], self.z[j] = bid, self.bidder.agent
            changed = True
        if changed:
            self._touched()

    def _outbids(self, bid, j):
        """Whether this lead's `bid` beats what it knows of task j (a tie: the lower agent id)."""
        if self.z[j] == NONE:
            return True
        if bid > self.y[j] + 1e-12:
            return True
        return abs(bid - self.y[j]) <= 1e-12 and self.bidder.agent < self.z[j]

    # --- phase 2 ------------------------------------------------------------------------------
    def message(self) -> dict:
        """What this lead tells its neighbours (a copy)."""
        return dict(sender=self.bidder.agent, round=self.round, y=self.y.copy(), z=self.z.copy(), s=dict(self.s))

    def wants_to_send(self) -> bool:
        """Event-driven: what it knows changed since its last message (and, on lossy links,
        in the `repeat_rounds` rounds after: a lost change is made good before the
        heartbeat), or a heartbeat is due."""
        return self.dirty or self.unchanged < self.repeat_rounds or \
            self.round - self.last_sent >= self.heartbeat_rounds

    def sent(self):
        self.last_sent, self.dirty = self.round, False

    def receive(self, msg: dict):
        """Phase 2: merge a neighbour's message by the conflict-resolution rules."""
        i, k = self.bidder.agent, int(msg["sender"])
        self.log.append((self.round, k))
        self.dropped.discard(k)                     # heard from again: it bids again
        self.s[k] = max(self.s.get(k, -1), int(msg["round"]))
        sk = msg["s"]
        before = (self.y.copy(), self.z.copy())
        for j in range(len(self.tasks.ids)):
            if j in self.frozen:
                continue
            zkj = int(msg["z"][j])
            if zkj in self.dropped:                 # a stale bid of a lead gone silent
                self._resolve(j, i, k, 0.0, NONE, sk)
            else:
                self._resolve(j, i, k, float(msg["y"][j]), zkj, sk)
        for m, t in sk.items():
            if m != i and m in self.s:
                self.s[m] = max(self.s[m], int(t))
        self._release_lost()
        if not (np.array_equal(before[0], self.y) and np.array_equal(before[1], self.z)):
            self._touched()

    def _newer(self, sk, m):
        return int(sk.get(m, -1)) > self.s.get(m, -1)

    def _resolve(self, j, i, k, ykj, zkj, sk):
        """Choi, Brunet & How 2009, table 1: update (take k's bid), reset, or leave."""
        yij, zij = self.y[j], int(self.z[j])

        def update():
            self.y[j], self.z[j] = ykj, zkj

        def reset():
            self.y[j], self.z[j] = 0.0, NONE

        def higher():
            return ykj > yij + 1e-12 or (abs(ykj - yij) <= 1e-12 and zkj != NONE and (zij == NONE or zkj < zij))
        if zkj == k:
            if zij == i or zij == NONE:
                if zij == NONE or higher():
                    update()
            elif zij == k:
                update()
            elif self._newer(sk, zij) or higher():
                update()
        elif zkj == i:
            if zij == k:
                reset()
            elif zij not in (i, NONE) and self._newer(sk, zij):
                reset()
        elif zkj == NONE:
            if zij == k:
                update()
            elif zij not in (i, NONE) and self._newer(sk, zij):
                update()
        else:                                       # k thinks a third lead m wins
            m = zkj
            if zij == i:
                if self._newer(sk, m) and higher():
                    update()
            elif zij == k:
                if self._newer(sk, m):
                    update()
                else:
                    reset()
            elif zij == m:
                if self._newer(sk, m):
                    update()
            elif zij == NONE:
                if self._newer(sk, m):
                    update()
            else:                                   # i thinks a fourth lead n wins
                n = zij
                if self._newer(sk, m) and self._newer(sk, n):
                    update()
                elif self._newer(sk, m) and higher():
                    update()
                elif self._newer(sk, n) and not self._newer(sk, m):
                    reset()

    def _release_lost(self):
        """A task of its bundle another lead now wins: it and every task added after it go
        (their bids depended on it)."""
        me = self.bidder.agent
        for n, j in enumerate(self.bundle):
            if j not in self.frozen and self.z[j] != me:
                for later in self.bundle[n + 1:]:
                    if later not in self.frozen and self.z[later] == me:
                        self.y[later], self.z[later] = 0.0, NONE
                self.bundle = self.bundle[:n]
                self.path = [t for t in self.path if t in self.bundle]
                return

    # --- rounds --------------------------------------------------------------------------------
    def drop_silent(self):
        """Bids of a lead not heard of for silence_rounds are dropped (its sub-swarm is gone
        or out of reach): it is no longer bid against."""
        for a in list(self.s):
            if a != self.bidder.agent and a not in self.dropped and self.round - self.s[a] > self.silence_rounds:
                self.dropped.add(a)
                gone = self.z == a
                if gone.any():
                    self.y[gone], self.z[gone] = 0.0, NONE
                self._touched()

    def next_round(self):
        self.round += 1
        self.s[self.bidder.agent] = self.round
        self.unchanged += 1

    def _touched(self):
        self.unchanged, self.dirty = 0, True

    def settled(self, rounds: int) -> bool:
        """Nothing it knows changed for `rounds` rounds (twice the network's diameter bounds
        it), and it has fresh news of every lead it still bids against: one overdue (its
        heartbeat not come) may be gone, which only its silence will tell."""
        overdue = [a for a, t in self.s.items()
                   if a != self.bidder.agent and a not in self.dropped and self.round - t > self.news_rounds]
        return self.unchanged >= rounds and not (overdue and self.wait_for_news)

    def claim_prior(self, claims: dict):
        """Before the auction: task index -> the lead whose route held it when last heard of
        (the beacons). A claim is stale news of that lead: its own fresh message, or one that
        relays it, replaces it; no other lead's bid outbids it, so a lead out of reach keeps
        what it flies toward (CBBA-PR) until its silence drops it."""
        for j, agent in claims.items():
            if j not in self.frozen and agent != self.bidder.agent and agent in self.s:
                self.y[j], self.z[j] = math.inf, agent

    @property
    def news_rounds(self) -> int:
        """How old the news of a live lead can be: a heartbeat per hop of the longest chain of
        leads (news of a far lead comes relayed in its neighbours' heartbeats)."""
        return self.heartbeat_rounds * max(2, len(self.agents))

    def start_auction(self):
        """New information: what it knew is to be agreed on again."""
        self.unchanged, self.dirty = 0, True

    def route(self) -> list:
        """The mission's target ids of its path, in flying order."""
        return [int(self.tasks.ids[j]) for j in self.path]
