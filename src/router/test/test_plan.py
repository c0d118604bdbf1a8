"""The plan rules (router/plan.py): goal seeds, prefetch, unplannable triplets, plan assembly,
the pool's identity and the cache key."""
import numpy as np
import pytest

from router.mission import MissionError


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
