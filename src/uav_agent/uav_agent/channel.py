"""The radio links between the sub-swarms' leads (and a ground station), no ROS: the mission's
`comms:` section as a channel model, seeded and stepped in rounds, so that the batch engine
and the graph's channel node deliver the same messages at the same rounds.

A message between two nodes goes over a link when they are within `range_m` of each other
and, with `line_of_sight`, the straight line between them clears the terrain (with the
earth's curvature and refraction); each link loses each message with probability `loss`
(drawn from a generator seeded by the mission's seed, the round, the sender, the link's
ends); a hop takes ceil(delay_s / round_s) rounds, at least one. With `relay` a message
floods: every node that got it passes it on over its own links (each hop lossy and delayed
again), so two leads out of each other's reach hear each other through a third."""
import math
from dataclasses import dataclass

import numpy as np

EARTH_RADIUS_M = 6378137.0
LOS_STEP_CELLS = 0.5          # the terrain sampled along a line of sight every half cell


@dataclass(frozen=True)
class Comms:
    """The mission's `comms:` section: the one home of its defaults and checks."""
    range_m: float = 30000.0        # a link's longest distance, m
    loss: float = 0.0               # the chance a link loses a message, [0, 1)
    delay_s: float = 0.0            # a hop's delay, s (a round at least)
    relay: bool = True              # messages are passed on, lead to lead
    line_of_sight: bool = True      # a link needs a line of sight over the terrain
    round_s: float = 0.5            # sim seconds of a consensus round
    seed: int = 1
    ground_station: bool = True     # the ground station at the depot is a node of the network

    def problems(self) -> list:
        """(field, what is wrong) of every check that fails."""
        out = []
        if not (isinstance(self.range_m, (int, float)) and math.isfinite(self.range_m) and self.range_m > 0):
            out.append(("range_m", f"expected metres > 0, got {self.range_m!r}"))
        if not (isinstance(self.loss, (int, float)) and 0.0 <= self.loss < 1.0):
            out.append(("loss", f"expected a probability in [0, 1), got {self.loss!r}"))
        if not (isinstance(self.delay_s, (int, float)) and 0.0 <= self.delay_s < 3600.0):
            out.append(("delay_s", f"expected seconds >= 0, got {self.delay_s!r}"))
        if not (isinstance(self.round_s, (int, float)) and 0.0 < self.round_s <= 60.0):
            out.append(("round_s", f"expected seconds in (0, 60], got {self.round_s!r}"))
        return out

    @property
    def hop_rounds(self) -> int:
        return max(1, int(math.ceil(self.delay_s / self.round_s - 1e-9)))


def line_of_sight(elevation, grid, a, b, curvature_coeff=0.75) -> bool:
    """Whether the straight line between the 3-D points a and b (map x, y and z above the
    sea) clears the terrain of `elevation` (rows x cols, row 0 north) on `grid`, with the
    earth's curvature and refraction (the drop k d^2 / 2R at each point's distances from
    both ends' horizon, as the terrain server's intervisibility counts it)."""
    (ax, ay, az), (bx, by, bz) = a, b
    d = math.hypot(bx - ax, by - ay)
    n = max(2, int(d / (LOS_STEP_CELLS * grid.cell_size)) + 1)
    t = np.linspace(0.0, 1.0, n)[1:-1]
    if not len(t):
        return True
    x, y = ax + t * (bx - ax), ay + t * (by - ay)
    inside = np.asarray(grid.contains(x, y), dtype=bool)
    if not inside.any():
        return True
    rows, cols = grid.cell_of(x[inside], y[inside])
    ground = elevation[rows, cols]
    # the earth bulges under the chord by d1 d2 / 2R at distances d1, d2 from its ends (R the
    # effective radius: curvature_coeff 0.75 = the 4/3-earth radio horizon)
    bulge = curvature_coeff * (t[inside] * d) * ((1.0 - t[inside]) * d) / (2.0 * EARTH_RADIUS_M)
    line = az + t[inside] * (bz - az) - bulge
    return bool(np.all(line > ground))


class Channel:
    """links(positions) and deliver(round, sender, positions) of a Comms model; los(a, b)
    -> bool the terrain's line of sight (None: open ground)."""

    def __init__(self, comms: Comms, los=None):
        self.comms, self.los = comms, los
        self.sent = 0                  # messages handed to it
        self.hops = 0                  # link transmissions, lost ones included
        self.lost = 0
        self.deliveries = set()        # (key, sender, receiver, round) of every delivery made

    def links(self, positions: dict) -> dict:
        """node -> the nodes it has a link to (in range, and in sight where that counts)."""
        nodes = sorted(positions, key=_key)
        out = {a: set() for a in nodes}
        for i, a in enumerate(nodes):
            for b in nodes[i + 1:]:
                pa, pb = positions[a], positions[b]
                if math.hypot(pb[0] - pa[0], pb[1] - pa[1]) > self.comms.range_m:
                    continue
                if self.comms.line_of_sight and self.los is not None and not self.los(pa, pb):
                    continue
                out[a].add(b)
                out[b].add(a)
        return out

    def diameter(self, positions: dict) -> int:
        """The most hops between two nodes that reach each other (over relays where
        comms.relay; one hop otherwise), at least 1."""
        links = self.links(positions)
        if not self.comms.relay:
            return 1
        worst = 1
        for start in links:
            hops, frontier = {start: 0}, [start]
            while frontier:
                nxt = []
                for a in frontier:
                    for b in links[a] - hops.keys():
                        hops[b] = hops[a] + 1
                        nxt.append(b)
                frontier = nxt
            worst = max(worst, max(hops.values()))
        return worst

    def _lost(self, key, round_, sender, a, b) -> bool:
        if self.comms.loss <= 0.0:
            return False
        draw = np.random.default_rng([self.comms.seed, *key, round_, _key(sender), _key(a), _key(b)]).random()
        return bool(draw < self.comms.loss)

    def deliver(self, round_, sender, positions: dict, key=()) -> dict:
        """receiver -> the round a message `sender` sends in `round_` arrives at it (the
        earliest over the surviving paths; relayed only where comms.relay). key: non-negative
        integers that tell this exchange's draws from another's (which auction, which beacon)."""
        self.sent += 1
        links = self.links(positions)
        hop = self.comms.hop_rounds
        arrival = {sender: round_}
        frontier = [sender]
        while frontier:
            nxt = []
            for a in sorted(frontier, key=_key):
                for b in sorted(links.get(a, ()), key=_key):
                    if b in arrival:
                        continue
                    self.hops += 1
                    if self._lost(key, round_, sender, a, b):
                        self.lost += 1
                        continue
                    arrival[b] = arrival[a] + hop
                    nxt.append(b)
            frontier = nxt if self.comms.relay else []
        del arrival[sender]
        self.deliveries |= {(tuple(key), sender, receiver, at) for receiver, at in arrival.items()}
        return arrival


def _key(node) -> int:
    """An integer for a node of the network (a sub-swarm id, or 'ground')."""
    return GROUND_KEY if node == GROUND else int(node)


GROUND = "ground"             # the ground station's node
GROUND_KEY = 65535            # its number in the draws' seeds (beyond any sub-swarm's)
