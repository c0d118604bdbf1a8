"""Re-tasking in flight (no ROS): which open targets each sub-swarm still flying serves, in
which order, and which targets are dropped and why.

The problem is a prize-collecting vehicle routing problem with a start of its own per
vehicle: every sub-swarm starts where its reference will be at the revision's tick, has the
capacity and the endurance it has left, and flies home to the depot (or, for the clairvoyant
reference, ends where it will be lost). The plan serves the most value, then the least
cost, and is solved exactly: for each vehicle the best order of every subset of the open
targets (Held-Karp), then the best split of the targets between the vehicles (a subset
convolution, 3^n per vehicle). Exact up to MAX_EXACT open targets; beyond that a
prize-collecting VRP (PyVRP's hybrid genetic search, seeded and stopped after a fixed number
of iterations so that a run is reproducible: a target is an optional client whose prize is
its value scaled above any route's metres, each vehicle a type of its own starting at its
start, capacity and metres it has left; a vehicle that need not return ends at a depot
every point reaches at no cost), so that no target is dropped for a horizon.

Costs are an estimate the caller gives as a matrix over the nodes [depot, vehicle starts,
targets] (for example straight-line metres); the planner then plans each chosen route's
triplets, and `trim_for_endurance` drops what the flown reference shows a vehicle cannot
carry home.
"""
import math
from dataclasses import dataclass, field

import numba as nb
import numpy as np

MAX_EXACT = 13            # open targets solved exactly (3^13 subset pairs per vehicle); beyond: PyVRP
PYVRP_ITERATIONS = 4000   # the prize-collecting search's iterations (a fixed count: the same answer every run)
INF = 1e300
DROP_CAPACITY = "capacity"      # the fleet left has too little capacity for every open target
DROP_ENDURANCE = "endurance"    # no sub-swarm can reach it and come home in the flight time it has left
DROP_UNREACHABLE = "unreachable"  # no planner could plan a path to it
DROP_RISK = "risk"              # its expected value under attrition is below what the detour risks for the targets after it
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
    if n > MAX_EXACT and vehicles:
        routes = prize_collecting(length, vehicles, demand, value)
        return _assignment(routes, vehicles, demand, value, length, {})
    dropped = {}
    keep = np.arange(n)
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
    return _assignment(routes, vehicles, demand, value, length, dropped)


def _assignment(routes, vehicles, demand, value, length, dropped) -> Assignment:
    """The Assignment of `routes` (sub-swarm -> target positions), each target not served
    named with why: no fleet, too little capacity, else too little endurance."""
    first = 1 + len(vehicles)
    served = {t for r in routes.values() for t in r}
    room = sum(v.capacity for v in vehicles)
    for t in range(len(demand)):
        if t in served or t in dropped:
            continue
        if not vehicles:
            dropped[t] = DROP_NO_FLEET
        elif room < int(demand.sum()) or all(v.capacity < demand[t] for v in vehicles):
            dropped[t] = DROP_CAPACITY
        else:
            dropped[t] = DROP_ENDURANCE
    cost = 0.0
    for i, v in enumerate(vehicles):
        stops = [1 + i] + [first + t for t in routes.get(v.subswarm, [])] + ([0] if v.must_return else [])
        if len(stops) > 2 or (len(stops) == 2 and not v.must_return):
            cost += float(sum(length[a, b] for a, b in zip(stops, stops[1:])))
    return Assignment(routes, dropped, float(sum(value[t] for t in served)), cost)


def prize_collecting(length, vehicles, demand, value) -> dict:
    """sub-swarm -> target positions in flying order: the prize-collecting VRP over the nodes
    [depot, each vehicle's start, each open target] of `length` (metres) by PyVRP. Value
    first: a target's prize is its value times more metres than any route can fly, so the
    search serves the most value and, among equal values, flies the fewest metres. A unit of
    value is worth a round trip over the longest edge (more than any target's detour can cost,
    and no more: a larger scale drowns the search's penalties for overloaded routes)."""
    from pyvrp import Model, PenaltyParams, Solution, SolveParams
    from pyvrp.stop import MaxIterations
    n, first = len(demand), 1 + len(vehicles)
    finite = length[np.isfinite(length) & (length < INF / 2)]
    scale = 2 * int(math.ceil(float(finite.max()) if len(finite) else 1.0)) + 1
    model = Model()
    points = [model.add_location(x=0, y=0) for _ in range(first + n + 1)]   # coordinates unused: the edges say
    depot = model.add_depot(points[0])
    starts = [model.add_depot(points[1 + i]) for i in range(len(vehicles))]
    anywhere = model.add_depot(points[first + n])        # where a vehicle that need not return ends
    for t in range(n):                                   # client t is open target t
        model.add_client(points[first + t], delivery=[int(demand[t])], prize=int(round(float(value[t]) * scale)),
                         required=False)
    for i, v in enumerate(vehicles):
        reach = int(v.endurance_m) if math.isfinite(v.endurance_m) else 2 ** 62
        model.add_vehicle_type(num_available=1, capacity=[int(v.capacity)], start_depot=starts[i],
                               end_depot=depot if v.must_return else anywhere, max_distance=reach, name=str(i))
    index = list(range(first + n))
    for a in index:
        for b in index:
            if a != b:
                d = float(length[a, b])
                model.add_edge(points[a], points[b], distance=int(round(d)) if d < INF / 2 else 2 ** 44)
        model.add_edge(points[a], points[first + n], distance=0)        # any point reaches `anywhere` free
        model.add_edge(points[first + n], points[a], distance=2 ** 44)
    # the load and distance penalties must be able to outweigh the largest prize (PyVRP caps
    # them at 1e5 by default, below a prize: the search would then overload routes for good);
    # the empty solution starts the search, so that a feasible best always exists
    largest = max((int(round(float(v) * scale)) for v in value), default=1)
    params = SolveParams(penalty=PenaltyParams(max_penalty=float(10 * largest)))
    result = model.solve(stop=MaxIterations(PYVRP_ITERATIONS), seed=1, display=False, collect_stats=False,
                         params=params, initial_solution=Solution(model.data(), []))
    if not result.best.is_feasible():
        raise RuntimeError(f"the prize-collecting search found no feasible routes for {n} targets and "
                           f"{len(vehicles)} sub-swarms (PyVRP: {result.summary()})")
    routes = {}
    for route in result.best.routes():
        v = vehicles[int(route.vehicle_type())]
        order = [a.idx for a in route if a.is_client()]
        if order:
            routes[v.subswarm] = [int(t) for t in order]
    return routes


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
