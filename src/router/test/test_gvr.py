"""The GVR router core: parsing, costs, operators keep every target once, capacity."""
import os
import pathlib

import numpy as np
import pytest

from router.cvrplib import read_sol, read_vrp, rounded_distances
from router.gvr import Gvr, GvrSettings, feasible

SHARED = pathlib.Path(os.environ.get("SWARM_SHARED", pathlib.Path(__file__).resolve().parents[3].parent / "shared"))
CVRP = SHARED / "benchmarks" / "cvrp"


@pytest.fixture(scope="module")
def a32():
    inst = read_vrp(CVRP / "A-n32-k5.vrp")
    return inst, rounded_distances(inst.coords)


def test_the_best_known_solution_costs_what_cvrplib_says(a32):
    inst, D = a32
    routes, cost = read_sol(CVRP / "A-n32-k5.sol")
    router = Gvr(D, inst.demand, inst.capacity)
    assert router.cost(routes) == cost == 784
    assert feasible(routes, inst.demand, inst.capacity, inst.customers)


def test_operators_keep_every_target_exactly_once_and_repair_restores_capacity(a32):
    inst, D = a32
    router = Gvr(D, inst.demand, inst.capacity, seed=3)
    a = router.make(router.random_solution())
    b = router.make(router.random_solution())
    for _ in range(300):
        child = router.mutate(router.crossover(a, b))
        assert sorted(c for r in child for c in r) == list(range(1, inst.customers + 1))
        repaired = router.repair(child)
        assert feasible(repaired, inst.demand, inst.capacity, inst.customers)


def test_the_fleet_is_a_hard_constraint_when_demand_allows_it():
    # the default mission's shape: 12 unit targets, capacity 3, 4 sub-swarms: every route full
    rng = np.random.default_rng(7)
    points = rng.uniform(0, 40000, size=(13, 2))
    D = np.hypot(*(points[:, None, :] - points[None, :, :]).transpose(2, 0, 1))
    demand = np.array([0] + [1] * 12)
    router = Gvr(D, demand, 3, GvrSettings(population=8), seed=2, max_routes=4)
    a, b = router.make(router.random_solution()), router.make(router.random_solution())
    for _ in range(300):
        child = router.make(router.mutate(router.crossover(a, b)))
        assert feasible(child.routes, demand, 3, 12, max_routes=4), child.routes
        assert router.fleet_penalty(child.routes) == 0
        a, b = b, child
    best = router.run(generations=200).best
    assert feasible(best.routes, demand, 3, 12, max_routes=4) and len(best.routes) == 4


def test_a_fleet_too_small_for_the_demand_is_refused():
    with pytest.raises(ValueError, match="total demand 12 exceeds 3 vehicles x capacity 3"):
        Gvr(np.ones((13, 13)), np.array([0] + [1] * 12), 3, max_routes=3)


def test_fixed_fleet_on_cvrplib(a32):
    inst, D = a32
    best = Gvr(D, inst.demand, inst.capacity, GvrSettings(population=10), seed=5, max_routes=5).run(generations=300).best
    assert feasible(best.routes, inst.demand, inst.capacity, inst.customers, max_routes=5)
    assert best.cost <= 784 * 1.05


def test_local_search_never_worsens_and_stays_feasible(a32):
    inst, D = a32
    router = Gvr(D, inst.demand, inst.capacity, seed=4)
    for _ in range(20):
        routes = router.repair(router.random_solution())
        improved = router.local_search(routes)
        assert router.cost(improved) <= router.cost(routes)
        assert feasible(improved, inst.demand, inst.capacity, inst.customers)


def test_same_seed_same_result(a32):
    inst, D = a32
    runs = [Gvr(D, inst.demand, inst.capacity, GvrSettings(population=10), seed=5).run(generations=300) for _ in range(2)]
    assert runs[0].best.routes == runs[1].best.routes and runs[0].best.cost == runs[1].best.cost
    assert runs[0].best.cost <= 784 * 1.05
