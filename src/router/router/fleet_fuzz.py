"""Seeded random missions for the fleet constraint, without ROS: whether the router's GA
(the triplet-oracle path the node runs) ever returns more routes than a mission has
sub-swarms. Used by the test (src/router/test/test_fleet.py) and `make bench-fleet`."""
import numpy as np

from .gvr import Gvr, GvrSettings, feasible
from .oracle_ga import evolve_with_triplets
from .triplets import TripletCache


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
    (often exactly), then shuffled: a mission with a fleet that fits by construction.
    Returns (points, demand, capacity, sub-swarms)."""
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


def fleet_fuzz(missions, seed=12, generations=3):
    """Route `missions` random missions; count those whose best plan has more routes than
    sub-swarms, those infeasible otherwise, and those whose demand fills the fleet exactly."""
    rng = np.random.default_rng(seed)
    over, infeasible, full = [], [], 0
    for k in range(missions):
        points, demand, capacity, subswarms = random_mission(rng)
        full += int(demand.sum()) == capacity * subswarms
        D = np.hypot(*(points[:, None, :] - points[None, :, :]).transpose(2, 0, 1))
        gvr = Gvr(D, demand, capacity, GvrSettings(population=6), seed=k, max_routes=subswarms)
        cache = TripletCache("", {})
        best, _ = evolve_with_triplets(gvr, cache, euclidean_buyer(points, cache), generations=generations)
        if len(best.routes) > subswarms:
            over.append((k, len(best.routes), subswarms))
        elif not feasible(best.routes, demand, capacity, len(demand) - 1, subswarms):
            infeasible.append(k)
    return dict(missions=missions, routes_over_subswarms=len(over), infeasible=len(infeasible),
                fleet_exactly_full=full, first_over=over[:5], first_infeasible=infeasible[:5])
