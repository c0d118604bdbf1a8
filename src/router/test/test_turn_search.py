"""The local search that sees turns: its moves keep every target once and within capacity,
its estimate learns a turn penalty from the cache, and its descent finds the order a turn
penalty prefers, which the Euclidean search cannot."""
import itertools
import math

import numpy as np

from router.gvr import Gvr, GvrSettings
from router.oracle_ga import evolve_with_triplets
from router.triplets import TripletCache, route_triplets, routes_cost
from router.turn_search import TripletCosts, TurnEstimate, candidate_moves, descend, turn_angle

TURN_PENALTY = 5000.0          # cost units per radian of heading change at a target


def turn_oracle(points, cache):
    """A planner stand-in: length plus a penalty per radian of turn at the mid."""
    def buy(keys):
        for key in keys:
            s, m, e = (np.asarray(points[i], dtype=float) for i in key)
            first, second = float(np.hypot(*(m - s))), float(np.hypot(*(e - m)))
            turn = TURN_PENALTY * turn_angle(points, key)
            cache.put(key, first + second + turn, second + turn / 2, [], 1, first + second, turn, turn / 2)
    return buy


def test_turn_angle():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 1.0]])
    assert turn_angle(pts, (0, 1, 2)) == 0.0
    assert math.isclose(turn_angle(pts, (0, 1, 3)), math.pi / 2)
    assert turn_angle(pts, (0, 1, 0)) == math.pi


def test_candidate_moves_keep_every_target_once_and_within_capacity():
    routes = [[1, 2, 3], [4, 5]]
    demand = np.array([0, 1, 1, 1, 1, 1])
    neighbours = np.array([[0, 0, 0]] + [[v for v in range(1, 6) if v != u][:3] for u in range(1, 6)])
    moves = candidate_moves(routes, neighbours, demand, capacity=3)
    assert moves
    for changed, new in moves:
        after = [list(r) for r in routes]
        for a, r in zip(changed, new):
            after[a] = list(r)
        assert sorted(c for r in after for c in r) == [1, 2, 3, 4, 5]
        assert all(len(r) <= 3 for r in after)


def test_the_estimate_learns_the_turn_penalty_from_the_cache():
    rng = np.random.default_rng(3)
    points = rng.uniform(0, 20000, size=(12, 2))
    cache = TripletCache("", {})
    keys = [k for k in itertools.permutations(range(12), 3) if k[0] != k[1] != k[2]][:200]
    turn_oracle(points, cache)(keys)
    estimate = TurnEstimate(points)
    estimate.fit(cache, limit=1e12)
    for key in keys[:20]:
        full, half = estimate.costs(key)
        assert math.isclose(full, cache.get(key)["full"], rel_tol=1e-6)
        assert math.isclose(half, cache.get(key)["half"], rel_tol=1e-6)


def test_descent_finds_the_order_the_turn_penalty_prefers():
    # a zigzag of targets: the Euclidean tour turns sharply at each, the triplet costs punish it
    points = np.array([[0.0, 0.0], [4000.0, 0.0], [5000.0, 3000.0], [8000.0, 0.0], [9000.0, 3000.0],
                       [12000.0, 0.0]])
    demand = np.array([0, 1, 1, 1, 1, 1])
    cache = TripletCache("", {})
    buy = turn_oracle(points, cache)
    everything = [k for k in itertools.product(range(6), repeat=3) if k[0] != k[1] and k[1] != k[2]]
    buy([k for k in everything if k[1] != 0])
    costs = TripletCosts(cache, TurnEstimate(points))
    best = min((list(p) for p in itertools.permutations(range(1, 6))), key=lambda r: routes_cost([r], cache))
    neighbours = np.array([[0] * 4] + [[v for v in range(1, 6) if v != u] for u in range(1, 6)])
    start = [1, 2, 3, 4, 5]
    routes, applied = descend([start], costs, neighbours, demand, 5, lambda r: 0.0, 20)
    assert applied >= 1
    assert routes_cost(routes, cache) < routes_cost([start], cache)
    assert math.isclose(routes_cost(routes, cache), routes_cost([best], cache), rel_tol=0.02)


def test_the_ga_with_turn_moves_buys_its_candidates_and_never_does_worse_on_these_missions():
    rng = np.random.default_rng(7)
    worse = 0
    for mission in range(3):
        points = np.vstack([[0.0, 0.0], rng.uniform(2000, 20000, size=(10, 2))])
        demand = np.ones(11, np.int64)
        demand[0] = 0
        D = np.rint(np.hypot(*(points[:, None, :] - points[None, :, :]).transpose(2, 0, 1)))
        results = []
        for moves in (0, 3):
            cache = TripletCache("", {})
            gvr = Gvr(D, demand, 4, GvrSettings(population=8), seed=mission + 1)
            best, _ = evolve_with_triplets(gvr, cache, turn_oracle(points, cache), 6, points=points,
                                           turn_moves=moves)
            assert sorted(c for r in best.routes for c in r) == list(range(1, 11))
            assert all(key in cache for r in best.routes for key in route_triplets(r))
            results.append(routes_cost(best.routes, cache))
        worse += results[1] > results[0] + 1e-6
    assert worse == 0
