"""The GVR router core: parsing, costs, operators keep every target once, capacity."""
import os
import pathlib

import numpy as np
import pytest

from router.cvrplib import InstanceError, read_sol, read_vrp, rounded_distances
from router.gvr import Gvr, GvrSettings, feasible
from router.mission import MissionError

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


def test_rounding_is_per_edge():
    D = rounded_distances(np.array([[0.0, 0.0], [0.0, 1.5], [3.0, 4.0]]))
    assert D[0, 1] == 2.0 and D[0, 2] == 5.0


def test_bad_instance_files_are_named(tmp_path):
    bad = tmp_path / "bad.vrp"
    bad.write_text("NAME : bad\nDIMENSION : 3\nCAPACITY : 10\nNODE_COORD_SECTION\n1 0 0\n2 1 1\nDEMAND_SECTION\n1 0\n2 3\n3 4\n")
    with pytest.raises(InstanceError, match="NODE_COORD_SECTION has 2 rows, DIMENSION says 3"):
        read_vrp(bad)
    with pytest.raises(InstanceError, match="No such file"):
        read_vrp(tmp_path / "missing.vrp")


def test_routes_decode_into_overlapping_triplets_charged_full_then_half():
    from router.triplets import TripletCache, route_triplets, routes_cost
    assert route_triplets([5]) == [(0, 5, 0)]
    assert route_triplets([1, 2, 3]) == [(0, 1, 2), (1, 2, 3), (2, 3, 0)]
    cache = TripletCache("", {})
    for key, full, half in (((0, 1, 2), 10.0, 4.0), ((1, 2, 3), 12.0, 5.0), ((2, 3, 0), 9.0, 3.0), ((0, 5, 0), 7.0, 3.5)):
        cache.put(key, full, half, [], 1, full, 0.0, 0.0)
    assert routes_cost([[1, 2, 3]], cache) == 10.0 + 5.0 + 3.0
    assert routes_cost([[1, 2, 3], [5]], cache) == 18.0 + 7.0
    from router.triplets import missing
    assert missing([[[1, 2, 3]], [[3, 2, 1]]], cache) == [(0, 3, 2), (3, 2, 1), (2, 1, 0)]
    assert (cache.hits, cache.lookups) == (3, 6)
    # a triplet two solutions of one batch need is one purchase, not a hit
    assert missing([[[1, 4]], [[1, 4]], [[1, 2, 3]]], cache) == [(0, 1, 4), (1, 4, 0)]
    assert (cache.hits, cache.lookups) == (3 + 3, 6 + 5)


def test_route_waypoints_mark_every_target_by_construction_and_fly_over_it():
    from router.triplets import TripletCache, route_waypoints
    points = np.array([[0.0, 0.0], [1010.0, 20.0], [2030.0, 980.0], [990.0, 2010.0]])
    cache = TripletCache("", {})
    # cell-centre paths of the triplets of route 1, 2, 3 (depot 0 at both ends)
    cache.put((0, 1, 2), 1.0, 0.5, [(0, 0, 0), (500, 0, 0), (1000, 0, 0), (2000, 1000, 0)], 2, 1.0, 0.0, 0.0)
    cache.put((1, 2, 3), 1.0, 0.5, [(1000, 0, 0), (2000, 1000, 0), (1500, 1500, 0), (1000, 2000, 0)], 1, 1.0, 0.0, 0.0)
    cache.put((2, 3, 0), 1.0, 0.5, [(2000, 1000, 0), (1000, 2000, 0), (0, 1000, 0), (0, 0, 0)], 1, 1.0, 0.0, 0.0)
    waypoints, where = route_waypoints([1, 2, 3], cache, points)
    assert where == [2, 3, 5]
    for target, k in zip([1, 2, 3], where):
        assert waypoints[k][:2] == tuple(points[target])
    assert waypoints[-1] == (0, 0, 0) and len(waypoints) == 8
    single = TripletCache("", {})
    single.put((0, 2, 0), 1.0, 0.5, [(0, 0, 0), (2000, 1000, 0), (0, 0, 0)], 1, 1.0, 0.0, 0.0)
    assert route_waypoints([2], single)[1] == [1]


def test_goal_seed_prefetch_and_unplannable_rules():
    from router.plan import UNPLANNABLE, goal_seed, prefetch_key, unplannable_entry
    assert goal_seed(1, (0, 3, 7)) == 1000003 + 3 * 101 + 7
    assert goal_seed(2, (1, 2, 3)) != goal_seed(2, (3, 2, 1))
    nearest = np.array([[1, 2], [2, 0], [1, 0]])
    rng = np.random.default_rng(0)
    taken = set()
    keys = []
    while (key := prefetch_key(nearest, rng, taken.__contains__)) is not None:
        a, b, c = key
        assert len(set(key)) == 3 and b != 0 and b in nearest[a] and c in nearest[b]
        taken.add(key)
        keys.append(key)
    assert keys and len(keys) == len(set(keys))          # each once, then nothing left
    full, half, path, mid, cost, risk, half_risk = unplannable_entry(np.array([[0, 0], [5, 5], [9, 0]]), (0, 1, 2))
    assert full == half == cost == UNPLANNABLE and mid == 1 and path[1] == (5.0, 5.0, 0.0)


def test_plan_assembly_orders_routes_marks_targets_and_sums_costs():
    from router.plan import assemble_plan
    from router.triplets import TripletCache
    points = np.array([[0.0, 0.0], [1000.0, 0.0], [2000.0, 1000.0], [-1000.0, 0.0]])
    cache = TripletCache("", {})
    cache.put((0, 1, 2), 10.0, 4.0, [(0, 0, 0), (1000, 0, 0), (2000, 1000, 0)], 1, 8.0, 2.0, 1.0)
    cache.put((1, 2, 0), 9.0, 3.0, [(1000, 0, 0), (2000, 1000, 0), (0, 0, 0)], 1, 7.0, 2.0, 0.5)
    cache.put((0, 3, 0), 6.0, 3.0, [(0, 0, 0), (-1000, 0, 0), (0, 0, 0)], 1, 5.0, 1.0, 0.5)
    plan = assemble_plan([[3], [1, 2]], cache, points, [12, 8])
    assert [r.target_ids for r in plan.routes] == [[0, 1], [2]]      # longest route first
    assert [r.num_uavs for r in plan.routes] == [12, 8]
    first = plan.routes[0]
    assert first.target_at == {1: 0, 2: 1}
    assert first.cost == 10.0 + 3.0 and first.risk == 2.0 + 0.5     # full, then from the mid
    assert plan.routes[1].risk == 1.0 and plan.total_risk == 3.5
    assert first.triplet_index == [0, 1] and plan.routes[1].triplet_index == [2]
    assert plan.total_cost == 13.0 + 6.0
    with pytest.raises(MissionError, match="3 routes but the mission has 2 sub-swarms"):
        assemble_plan([[1], [2], [3]], cache_with_singles(points), points, [5, 5])


def test_a_plan_through_an_unplannable_triplet_is_a_mission_error():
    from router.plan import assemble_plan, unplannable_entry
    points = np.array([[0.0, 0.0], [1000.0, 0.0], [2000.0, 1000.0], [-1000.0, 0.0]])
    cache = cache_with_singles(points)
    cache.put((0, 2, 0), *unplannable_entry(points, (0, 2, 0)))
    with pytest.raises(MissionError, match=r"no planner could plan triplet\(s\) \(0, 2, 0\)"):
        assemble_plan([[1], [2], [3]], cache, points, [5, 5, 5])


def test_pool_identity_refuses_planners_that_disagree():
    from types import SimpleNamespace
    from router.plan import cache_key_material, pool_identity
    same = {n: SimpleNamespace(identity=("t" * 20, "s1")) for n in ("planner_0", "planner_1")}
    assert pool_identity(same) == ("t" * 20, "s1")
    mixed = dict(same, planner_2=SimpleNamespace(identity=("t" * 20, "s2")))
    with pytest.raises(MissionError, match="planner_2: terrain tttttttttttt, settings s2"):
        pool_identity(mixed)
    a = cache_key_material(("t", "s1"), {"alpha": 1.0}, np.zeros((2, 2)), 1)
    assert a != cache_key_material(("t", "s2"), {"alpha": 1.0}, np.zeros((2, 2)), 1)
    assert a != cache_key_material(("t", "s1"), {"alpha": 1.0}, np.zeros((2, 2)), 2)


def cache_with_singles(points):
    from router.triplets import TripletCache
    cache = TripletCache("", {})
    for t in (1, 2, 3):
        x, y = points[t]
        cache.put((0, t, 0), 1.0, 0.5, [(0, 0, 0), (x, y, 0), (0, 0, 0)], 1, 1.0, 0.0, 0.0)
    return cache


def test_a_hairpin_joint_between_two_triplet_paths_is_repaired_within_the_turn_limit():
    import math as _math
    from path_planner.evaluate import first_violation
    from router.joints import JointRule, joint_violations, route_joints
    from router.plan import assemble_plan
    from router.triplets import TripletCache, route_waypoints
    from terrain_server.grid import Grid
    grid = Grid(rows=100, cols=100, cell_size=100.0)
    points = np.array([[5050.0, 2050.0], [5050.0, 5050.0], [5050.0, 8050.0], [6050.0, 5050.0]])
    cache = TripletCache("", {})
    z = 0.0
    cache.put((0, 1, 2), 1.0, 0.5, [(5050, 2050, z), (5050, 5050, z), (5050, 8050, z)], 1, 1.0, 0.0, 0.0)
    # the next triplet left n2 heading south-south-east: 166 degrees from the first's arrival
    cache.put((1, 2, 3), 1.0, 0.5, [(5050, 5050, z), (5050, 8050, z), (5550, 6050, z), (6050, 5050, z)], 1, 1.0,
              0.0, 0.0)
    cache.put((2, 3, 0), 1.0, 0.5, [(5050, 8050, z), (6050, 5050, z), (6050, 3050, z), (5050, 2050, z)], 1, 1.0,
              0.0, 0.0)
    rule = JointRule(grid, _math.radians(45.0), 250.0)
    waypoints, where = route_waypoints([1, 2, 3], cache, points)
    assert joint_violations(rule, waypoints, route_joints(where)) == [where[1]]
    plan = assemble_plan([[1, 2, 3]], cache, points, [10], rule)
    assert (plan.joints, plan.joints_repaired) == (2, 1)
    route = plan.routes[0]
    rows, cols = grid.cell_of([p[0] for p in route.waypoints], [p[1] for p in route.waypoints])
    cells = np.ascontiguousarray(np.stack([rows, cols], axis=1).astype(np.int64))
    assert first_violation(cells, len(cells), rule.turn_limit, rule.min_leg_cells, grid.rows, grid.cols) < 0
    for k, target in route.target_at.items():
        assert route.waypoints[k][:2] == tuple(points[target + 1])      # still over every target
    unrepaired = assemble_plan([[1, 2, 3]], cache, points, [10]).routes[0]
    assert len(route.waypoints) > len(unrepaired.waypoints) and route.length_m > unrepaired.length_m
