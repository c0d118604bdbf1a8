"""Triplets of a route (overlapping, charged full then half), the triplet cache, and a route's
waypoints over every target (router/triplets.py)."""
import numpy as np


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
