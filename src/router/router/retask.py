"""Re-tasking in flight (no ROS): which open targets each sub-swarm still flying serves, in
which order, and which targets are dropped and why.

The problem is a prize-collecting vehicle routing problem with a start of its own per
vehicle: every sub-swarm starts where its reference will be at the revision's tick, has the
capacity and the endurance it has left, and flies home to the depot (or, for the clairvoyant
reference, ends where it will be lost). The plan serves the most value, then the least
cost, and is solved exactly: for each vehicle the best order of every subset of the open
targets (Held-Karp), then the best split of the targets between the vehicles (a subset
convolution, 3^n per vehicle). Exact up to MAX_EXACT open targets; beyond that the
MAX_EXACT most valuable (the nearest to the fleet first among equals) are re-planned and the
rest are named as dropped for the horizon.

Costs are an estimate the caller gives as a matrix over the nodes [depot, vehicle starts,
targets] (for example straight-line metres); the planner then plans each chosen route's
triplets, and `trim_for_endurance` drops what the flown reference shows a vehicle cannot
carry home.
"""
import math
from dataclasses import dataclass, field

import numba as nb
import numpy as np

MAX_EXACT = 13            # open targets solved exactly (3^13 subset pairs per vehicle)
INF = 1e300
DROP_CAPACITY = "capacity"      # the fleet left has too little capacity for every open target
DROP_ENDURANCE = "endurance"    # no sub-swarm can reach it and come home in the flight time it has left
DROP_UNREACHABLE = "unreachable"  # no planner could plan a path to it
DROP_RISK = "risk"              # its expected value under attrition is below what the detour risks for the targets after it
DROP_HORIZON = "horizon"        # beyond the MAX_EXACT most valuable open targets
DROP_NO_FLEET = "no sub-swarm left"


@dataclass(frozen=True)
class Vehicle:
    """A sub-swarm as the re-planner sees it."""
    subswarm: int
    capacity: int             # demand it can still serve
    endurance_m: float        # distance it can still fly (endurance left x ground speed), metres; inf: no limit
    must_return: bool = True  # False: its route ends at its last target (the clairvoyant's doomed sub-swarm)


@dataclass
class Assignment:
    routes: dict                                   # sub-swarm -> target ids in flying order
    dropped: dict = field(default_factory=dict)    # target id -> DROP_* reason
    value: float = 0.0
    cost: float = 0.0                              # estimated cost of the routes (the matrix's)


@nb.njit(cache=True)
def _tours(cost, start, depot, nodes, must_return):
    """Held-Karp from `start` over every subset of `nodes` (indices into cost): best[mask] the
    least cost of start -> the subset in some order -> depot (or ending at the last node if
    not must_return), last[mask] its last node's position in `nodes`, and dp for the order."""
    n = nodes.shape[0]
    size = 1 << n
    dp = np.full((size, max(n, 1)), INF)
    for j in range(n):
        dp[1 << j, j] = cost[start, nodes[j]]
    for mask in range(1, size):
        for j in range(n):
            if not (mask >> j) & 1:
                continue
            here = dp[mask, j]
            if here >= INF:
                continue
            for k in range(n):
                if (mask >> k) & 1:
                    continue
                other = mask | (1 << k)
                c = here + cost[nodes[j], nodes[k]]
                if c < dp[other, k]:
                    dp[other, k] = c
    best = np.full(size, INF)
    last = np.full(size, -1, dtype=np.int64)
    best[0] = cost[start, depot] if must_return else 0.0
    for mask in range(1, size):
        for j in range(n):
            if (mask >> j) & 1 and dp[mask, j] < INF:
                c = dp[mask, j] + (cost[nodes[j], depot] if must_return else 0.0)
                if c < best[mask]:
                    best[mask] = c
                    last[mask] = j
    return best, last, dp


@nb.njit(cache=True)
def _split(prev, tours):
    """out[mask] = min over sub of mask of prev[mask ^ sub] + tours[sub]; choice[mask] = sub."""
    size = prev.shape[0]
    out = np.full(size, INF)
    choice = np.zeros(size, dtype=np.int64)
    for mask in range(size):
        sub = mask
        while True:
            a = prev[mask ^ sub]
            b = tours[sub]
            if a < INF and b < INF and a + b < out[mask]:
                out[mask] = a + b
                choice[mask] = sub
            if sub == 0:
                break
            sub = (sub - 1) & mask
    return out, choice


def _order(dp, last, cost, nodes, mask):
    """The flying order (positions in nodes) of the best tour over `mask`."""
    order = []
    j = int(last[mask])
    while mask:
        order.append(j)
        rest = mask & ~(1 << j)
        if not rest:
            break
        j = min((k for k in range(len(nodes)) if (rest >> k) & 1),
                key=lambda k: dp[rest, k] + cost[nodes[k], nodes[j]])
        mask = rest
    return order[::-1]


def assign(length, vehicles, demand, value) -> Assignment:
    """The best assignment of the open targets. length: (nodes, nodes) estimated metres
    flown between the nodes [depot, each vehicle's start, each open target] (node_matrix);
    demand, value: per open target. Routes and dropped targets are given as positions in
    the target arrays; the cost is the routes' estimated metres."""
    length = np.ascontiguousarray(length, dtype=np.float64)
    depot, starts = 0, range(1, 1 + len(vehicles))
    demand = np.asarray(demand, dtype=np.int64)
    value = np.asarray(value, dtype=np.float64)
    n = len(demand)
    first = 1 + len(vehicles)
    if length.shape != (first + n, first + n):
        raise ValueError(f"length matrix {length.shape} for {len(vehicles)} vehicles and {n} targets")
    dropped = {}
    keep = np.arange(n)
    if n > MAX_EXACT:
        reach = np.array([min(length[s, first + t] for s in starts) for t in range(n)])
        keep = np.array(sorted(range(n), key=lambda t: (-value[t], reach[t]))[:MAX_EXACT])
        for t in sorted(set(range(n)) - set(keep.tolist())):
            dropped[t] = DROP_HORIZON
    nodes = (first + keep).astype(np.int64)
    k = len(nodes)
    size = 1 << k
    masks = np.arange(size)
    bits = (masks[:, None] >> np.arange(k)[None, :]) & 1
    mask_demand = bits @ demand[keep] if k else np.zeros(size, dtype=np.int64)
    mask_value = bits @ value[keep] if k else np.zeros(size)
    tours, orders = [], []
    for v, s in zip(vehicles, starts):
        best, last, dp = _tours(length, int(s), depot, nodes, v.must_return)
        ok = (mask_demand <= v.capacity) & (best <= v.endurance_m)
        tours.append(np.where(ok, best, INF))
        orders.append((dp, last, int(s)))
    total = np.full(size, INF)
    total[0] = 0.0
    choices = []
    for t in tours:
        total, choice = _split(total, t)
        choices.append(choice)
    feasible = total < INF
    top = mask_value[feasible].max() if feasible.any() else 0.0
    candidates = np.flatnonzero(feasible & (mask_value >= top - 1e-9))
    best_mask = int(candidates[np.argmin(total[candidates])]) if len(candidates) else 0
    routes = {}
    mask = best_mask
    for index in range(len(vehicles) - 1, -1, -1):
        sub = int(choices[index][mask])
        dp, last, s = orders[index]
        if sub:
            routes[vehicles[index].subswarm] = [int(keep[j]) for j in _order(dp, last, length, nodes, sub)]
        mask ^= sub
    served = {t for r in routes.values() for t in r}
    room = sum(v.capacity for v in vehicles)
    for t in range(n):
        if t in served or t in dropped:
            continue
        if not vehicles:
            dropped[t] = DROP_NO_FLEET
        elif room < int(demand[keep].sum()) or all(v.capacity < demand[t] for v in vehicles):
            dropped[t] = DROP_CAPACITY
        else:
            dropped[t] = DROP_ENDURANCE
    return Assignment(routes, dropped, float(mask_value[best_mask]) if k else 0.0,
                      float(total[best_mask]) if k else 0.0)


def node_matrix(depot_xy, starts, targets_xy, turn_radius=0.0):
    """(nodes, nodes) estimated metres over [depot, starts..., targets...]: straight lines,
    and from a start with a heading (x, y, heading rad; NaN: any) the arc of turning onto the
    first leg at `turn_radius` (a formation cannot turn on the spot)."""
    starts = np.asarray(starts, float).reshape(-1, 3)
    points = np.vstack([np.asarray(depot_xy, float).reshape(1, 2), starts[:, :2],
                        np.asarray(targets_xy, float).reshape(-1, 2)])
    d = np.hypot(points[:, None, 0] - points[None, :, 0], points[:, None, 1] - points[None, :, 1])
    for i, (x, y, heading) in enumerate(starts, start=1):
        if math.isfinite(heading):
            bearing = np.arctan2(points[:, 1] - y, points[:, 0] - x)
            turn = np.abs((bearing - heading + math.pi) % (2 * math.pi) - math.pi)
            d[i] += turn * turn_radius
    np.fill_diagonal(d, 0.0)
    return d


def exposure_matrix(points, kill, cell_size, origin=(0.0, 0.0)):
    """(k, k) metres of each straight leg between `points` (k, 2) that lie over a cell of the
    `kill` layer (rows x cols, row 0 north) > 0: an estimate of the risk a leg takes that the
    router weighs beside its length (the planner's paths then go round where they can)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    rows, cols = kill.shape
    out = np.zeros((len(points), len(points)))
    for a in range(len(points)):
        for b in range(a + 1, len(points)):
            length = float(np.hypot(*(points[b] - points[a])))
            samples = max(2, int(length / cell_size) + 1)
            f = np.linspace(0.0, 1.0, samples)
            x = points[a, 0] + f * (points[b, 0] - points[a, 0])
            y = points[a, 1] + f * (points[b, 1] - points[a, 1])
            c = np.clip(np.floor((x - origin[0]) / cell_size).astype(int), 0, cols - 1)
            r = np.clip(rows - 1 - np.floor((y - origin[1]) / cell_size).astype(int), 0, rows - 1)
            out[a, b] = out[b, a] = length * float(np.mean(kill[r, c] > 0))
    return out
