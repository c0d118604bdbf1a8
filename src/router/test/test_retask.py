"""The re-tasking solver: the most value, then the least cost, exactly (checked against brute
force), within capacity and endurance, and every dropped target named with its reason."""
import itertools
import math

import numpy as np
import pytest

from router.retask import DROP_CAPACITY, DROP_ENDURANCE, MAX_EXACT, Vehicle, assign, node_matrix, prize_collecting


def brute_force(length, vehicles, demand, value):
    """(value, cost) of the best assignment by enumerating every target's vehicle (or none)
    and every order."""
    n = len(demand)
    best = (-1.0, math.inf)
    for owner in itertools.product(range(-1, len(vehicles)), repeat=n):
        total_cost, ok = 0.0, True
        for v, vehicle in enumerate(vehicles):
            mine = [t for t in range(n) if owner[t] == v]
            if sum(demand[t] for t in mine) > vehicle.capacity:
                ok = False
                break
            start, first = 1 + v, 1 + len(vehicles)
            tours = []
            for order in itertools.permutations(mine):
                path = [start] + [first + t for t in order] + ([0] if vehicle.must_return else [])
                tours.append(sum(length[a, b] for a, b in zip(path, path[1:])))
            tour = min(tours) if tours else (length[start, 0] if vehicle.must_return else 0.0)
            if tour > vehicle.endurance_m:
                ok = False
                break
            total_cost += tour
        if not ok:
            continue
        got = sum(value[t] for t in range(n) if owner[t] >= 0)
        if got > best[0] + 1e-9 or (abs(got - best[0]) <= 1e-9 and total_cost < best[1]):
            best = (got, total_cost)
    return best


@pytest.mark.parametrize("seed", range(6))
def test_assign_equals_brute_force(seed):
    rng = np.random.default_rng(seed)
    n = 6
    targets = rng.uniform(0, 20000, size=(n, 2))
    starts = np.column_stack([rng.uniform(0, 20000, size=(2, 2)), rng.uniform(-math.pi, math.pi, 2)])
    length = node_matrix((10000.0, 10000.0), starts, targets, turn_radius=400.0)
    vehicles = [Vehicle(0, 2, float(rng.uniform(30000, 60000))), Vehicle(3, 3, float(rng.uniform(30000, 60000)),
                                                                        must_return=bool(seed % 2))]
    demand = rng.integers(1, 3, size=n)
    value = rng.choice([1.0, 2.0, 5.0], size=n)
    got = assign(length, vehicles, demand, value)
    want = brute_force(length, vehicles, demand, value)
    assert got.value == pytest.approx(want[0])
    assert got.cost == pytest.approx(want[1])
    served = [t for r in got.routes.values() for t in r]
    assert len(served) == len(set(served))
    assert set(served) | set(got.dropped) == set(range(n))
    assert set(got.routes) <= {0, 3}


def test_dropped_for_capacity_keeps_the_most_valuable():
    targets = np.array([(1000.0, 0.0), (2000.0, 0.0), (3000.0, 0.0), (4000.0, 0.0)])
    length = node_matrix((0.0, 0.0), [(0.0, 0.0, math.nan)], targets)
    got = assign(length, [Vehicle(0, 2, math.inf)], [1, 1, 1, 1], [1.0, 3.0, 1.0, 2.0])
    assert sorted(got.routes[0]) == [1, 3]
    assert got.dropped == {0: DROP_CAPACITY, 2: DROP_CAPACITY}


def test_dropped_for_endurance_when_capacity_would_do():
    targets = np.array([(1000.0, 0.0), (30000.0, 0.0)])
    length = node_matrix((0.0, 0.0), [(0.0, 0.0, math.nan)], targets)
    got = assign(length, [Vehicle(0, 5, 10000.0)], [1, 1], [1.0, 1.0])
    assert got.routes == {0: [0]}
    assert got.dropped == {1: DROP_ENDURANCE}


def test_beyond_the_exact_limit_every_target_is_planned_by_the_prize_collecting_search():
    n = MAX_EXACT + 7
    targets = np.column_stack([np.arange(1, n + 1) * 500.0, np.zeros(n)])
    length = node_matrix((0.0, 0.0), [(0.0, 0.0, math.nan)], targets)
    got = assign(length, [Vehicle(0, n, math.inf)], np.ones(n, dtype=int), np.ones(n))
    assert got.dropped == {} and sorted(got.routes[0]) == list(range(n))
    assert got.cost == pytest.approx(2 * n * 500.0)          # out along the line and home: the least there is


def test_beyond_the_exact_limit_capacity_keeps_the_most_valuable_and_names_the_rest():
    n = MAX_EXACT + 4
    rng = np.random.default_rng(3)
    targets = rng.uniform(-10000.0, 10000.0, size=(n, 2))
    value = np.where(np.arange(n) < 8, 3.0, 1.0)
    vehicles = [Vehicle(0, 5, math.inf), Vehicle(1, 5, math.inf)]
    length = node_matrix((0.0, 0.0), [(0.0, 0.0, math.nan), (1000.0, 0.0, math.nan)], targets)
    got = assign(length, vehicles, np.ones(n, dtype=int), value)
    served = [t for r in got.routes.values() for t in r]
    assert len(served) == len(set(served)) == 10 and set(range(8)) <= set(served)    # every 3 taken first
    assert set(got.dropped.values()) == {DROP_CAPACITY} and len(got.dropped) == n - 10


@pytest.mark.parametrize("seed", range(5))
def test_the_prize_collecting_search_finds_the_exact_optimum_where_both_can_solve(seed):
    rng = np.random.default_rng(seed)
    n = 9
    targets = rng.uniform(-15000.0, 15000.0, size=(n, 2))
    value = rng.integers(1, 4, size=n).astype(float)
    vehicles = [Vehicle(0, 3, 60000.0), Vehicle(1, 3, 60000.0, must_return=False)]
    length = node_matrix((0.0, 0.0), [(2000.0, 0.0, math.nan), (-2000.0, 500.0, math.nan)], targets)
    exact = assign(length, vehicles, np.ones(n, dtype=int), value)
    routes = prize_collecting(length, vehicles, np.ones(n, dtype=int), value)
    found = sum(value[t] for r in routes.values() for t in r)
    assert found == exact.value
    metres = 0.0
    for i, v in enumerate(vehicles):
        stops = [1 + i] + [3 + t for t in routes.get(v.subswarm, [])] + ([0] if v.must_return else [])
        metres += sum(length[a, b] for a, b in zip(stops, stops[1:]))
        assert len(routes.get(v.subswarm, [])) <= 3 and (len(stops) < 2 or
                                                         sum(length[a, b] for a, b in zip(stops, stops[1:])) <= 60000.0)
    assert metres <= 1.02 * exact.cost + 1.0


def test_a_start_with_a_heading_prefers_what_lies_ahead():
    targets = np.array([(2000.0, 0.0), (-2000.0, 0.0)])
    length = node_matrix((0.0, -5000.0), [(0.0, 0.0, 0.0)], targets, turn_radius=1000.0)
    got = assign(length, [Vehicle(0, 2, math.inf)], [1, 1], [1.0, 1.0])
    assert got.routes[0] == [0, 1]
