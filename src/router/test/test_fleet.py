"""The fleet as a hard constraint over many random missions: the router's GA (the triplet
oracle path the node runs) never returns more routes than the mission has sub-swarms."""
import numpy as np

from router.gvr import Gvr, GvrSettings, feasible
from router.oracle_ga import evolve_with_triplets
from router.plan import assemble_plan
from router.triplets import TripletCache

MISSIONS = 300


def euclidean_buyer(points, cache):
    """Stands in for the planner pool: a triplet's cost is its straight legs' length."""
    def buy(keys):
        for a, b, c in keys:
            first, second = np.hypot(*(points[b] - points[a])), np.hypot(*(points[c] - points[b]))
            path = [tuple(points[a]) + (0.0,), tuple(points[b]) + (0.0,), tuple(points[c]) + (0.0,)]
            cache.put((a, b, c), first + second, second, path, 1, first + second, 0.0, 0.0)
    return buy


def random_mission(rng):
    """Targets with demands 1-3 dealt into sub-swarms, each filled to at most its capacity
    (often exactly), then shuffled: a mission with a fleet that fits by construction."""
    capacity = int(rng.integers(3, 9))
    subswarms = int(rng.integers(1, 7))
    demand = []
    for _ in range(subswarms):
        room = capacity
        while room > 0 and rng.random() < 0.9:
            d = int(rng.integers(1, min(3, room) + 1))
            demand.append(d)
            room -= d
    demand = [0] + list(rng.permutation(demand or [1]))
    points = rng.uniform(0, 50000, size=(len(demand), 2))
    return points, np.array(demand), capacity, subswarms


def test_routes_never_outnumber_the_subswarms():
    rng = np.random.default_rng(12)
    over, infeasible = [], []
    for k in range(MISSIONS):
        points, demand, capacity, subswarms = random_mission(rng)
        D = np.hypot(*(points[:, None, :] - points[None, :, :]).transpose(2, 0, 1))
        gvr = Gvr(D, demand, capacity, GvrSettings(population=6), seed=k, max_routes=subswarms)
        cache = TripletCache("", {})
        best, _ = evolve_with_triplets(gvr, cache, euclidean_buyer(points, cache), generations=3)
        if len(best.routes) > subswarms:
            over.append((k, len(best.routes), subswarms))
            continue
        if not feasible(best.routes, demand, capacity, len(demand) - 1, subswarms):
            infeasible.append(k)
        assemble_plan(best.routes, cache, points, [4] * subswarms)      # raises on more routes
    assert not over, f"{len(over)} of {MISSIONS} missions got more routes than sub-swarms: {over[:5]}"
    assert not infeasible
