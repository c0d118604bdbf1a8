"""Routes re-planned from a pose: they start exactly at the pose, turn within the planner's
limit there, fly over their targets and home; a pose over its next target flies straight on;
routes the endurance cannot carry lose their least valuable target, named."""
import math

import numpy as np
import pytest

from path_planner.problem import PlannerSettings, Surface, VehicleModel, Weights
from router.monitor import survival_odds
from router.replan import BACK_CELLS, Fleet, TripletPaths, expected_value, flight_s, plan_route, replan, revision_of
from router.retask import DROP_ENDURANCE, DROP_RISK
from uav_agent.formation import Formation
from uav_agent.swarm import build_swarm

CELL = 250.0
DEPOT = np.array([5000.0, 5000.0])
TARGETS = np.array([[12000.0, 9000.0], [8000.0, 16000.0], [16000.0, 16000.0]])


@pytest.fixture(scope="module")
def paths():
    n = 100
    flat = Surface(*(np.zeros((n, n)) for _ in range(4)), cell_size=CELL)
    return TripletPaths.in_process(flat, Weights(), VehicleModel(), PlannerSettings(population=12, generations=10), seed=3)


@pytest.fixture(scope="module")
def setup():
    return build_swarm(Formation(NumInitUavs=8), [np.array([DEPOT, DEPOT + (1000.0, 0.0)])] * 2, sizes=[4, 4])


def heading_of(a, b):
    return math.atan2(b[1] - a[1], b[0] - a[0])


def test_a_route_from_a_pose_starts_there_and_turns_within_the_limit(paths):
    pose = (9000.0, 6000.0, math.radians(100.0))        # heading north-west of the first target
    xy, over, unreachable = plan_route(Fleet(0, pose, 3, math.inf, 30.0), TARGETS, [0, 2], DEPOT, paths.paths, CELL)
    assert unreachable is None
    assert tuple(xy[0]) == pose[:2] and tuple(xy[-1]) == tuple(DEPOT)
    assert [tuple(p) for p in xy[over]] == [tuple(TARGETS[0]), tuple(TARGETS[2])]
    turn = abs((heading_of(xy[0], xy[1]) - pose[2] + math.pi) % (2 * math.pi) - math.pi)
    # the limit holds at the pose's cell; the back point's cell centre bends the pose's heading
    # by at most atan(0.5 / BACK_CELLS[0]) ... the widest back point tried
    assert turn <= math.radians(45.0) + math.atan(0.5 / BACK_CELLS[0]) + 1e-9


def test_a_pose_over_its_next_target_flies_straight_on(paths):
    pose = (TARGETS[1][0] + 50.0, TARGETS[1][1] - 60.0, math.radians(90.0))
    xy, over, unreachable = plan_route(Fleet(0, pose, 3, math.inf, 30.0), TARGETS, [1], DEPOT, paths.paths, CELL)
    assert unreachable is None and tuple(xy[0]) == pose[:2] and tuple(xy[over][0]) == tuple(TARGETS[1])


def test_a_route_from_the_depot_is_the_take_off_route(paths):
    start = (DEPOT[0], DEPOT[1], math.nan)
    xy, over, _ = plan_route(Fleet(0, start, 3, math.inf, 30.0), TARGETS, [0], DEPOT, paths.paths, CELL)
    assert tuple(xy[0]) == tuple(DEPOT) == tuple(xy[-1]) and [tuple(p) for p in xy[over]] == [tuple(TARGETS[0])]


def test_endurance_drops_the_least_valuable_target_first(paths, setup):
    value = np.array([3.0, 1.0, 2.0])
    demand = np.ones(3, dtype=int)
    start = (9000.0, 6000.0, math.radians(90.0))
    unlimited = replan([Fleet(0, start, 3, math.inf, 30.0)], [0, 1, 2], TARGETS, demand, value, DEPOT,
                       paths.paths, setup, CELL, 400.0)
    full = flight_s(setup, Fleet(0, start, 3, math.inf, 30.0), *unlimited.flown[0])
    short = replan([Fleet(0, start, 3, 0.8 * full, 30.0)], [0, 1, 2], TARGETS, demand, value, DEPOT,
                   paths.paths, setup, CELL, 400.0)
    assert sorted(unlimited.routes[0]) == [0, 1, 2]
    assert 1 not in short.routes[0] and short.dropped[1] == DROP_ENDURANCE
    assert flight_s(setup, Fleet(0, start, 3, math.inf, 30.0), *short.flown[0]) <= 0.8 * full
    revision = revision_of(4, 600, "test", short, [0], gone=[1])
    assert revision.tick == 600 and [r.subswarm for r in revision.routes] == [0] and revision.gone == (1,)


def test_search_nodes_follow_the_targets_plan_and_keep_off_kill_zones(paths, setup):
    # nodes 3 to 5 are search areas (demand 0): the targets' plan is the one without them,
    # the areas inserted into it; node 5's every leg crosses a kill zone
    nodes = np.vstack([TARGETS, [[6000.0, 9000.0], [15000.0, 6000.0], [20000.0, 20000.0]]])
    demand, value = np.array([1, 1, 1, 0, 0, 0]), np.array([1.0, 2.0, 1.0, 1e-3, 1e-3, 1e-3])
    fleet = [Fleet(0, (9000.0, 6000.0, math.radians(90.0)), 2, math.inf, 30.0),
             Fleet(1, (7000.0, 8000.0, math.radians(180.0)), 2, math.inf, 30.0)]

    def exposure(points):           # metres over a kill zone: every leg to or from (20 km, 20 km)
        far = np.hypot(points[:, 0] - 20000.0, points[:, 1] - 20000.0) < 1.0
        return 1000.0 * (far[:, None] | far[None, :]) * ~np.eye(len(points), dtype=bool)
    plain = replan(fleet, [0, 1, 2], nodes, demand, value, DEPOT, paths.paths, setup, CELL, 400.0, exposure)
    got = replan(fleet, [0, 1, 2, 3, 4, 5], nodes, demand, value, DEPOT, paths.paths, setup, CELL, 400.0, exposure,
                 search={3, 4, 5})
    for s in (0, 1):
        targets = [t for t in got.routes.get(s, []) if t < 3]
        assert targets == plain.routes.get(s, [])                     # the same targets, same order
    assert sorted(t for r in got.routes.values() for t in r if t >= 3) == [3, 4]
    assert got.dropped == plain.dropped


def test_a_target_deep_in_a_kill_zone_is_dropped_for_the_targets_it_puts_at_risk(paths, setup):
    # target 2 lies in a lethal zone the route to target 1 would have to come out of
    value, demand = np.array([1.0, 3.0, 1.0]), np.ones(3, dtype=int)
    fleet = [Fleet(0, (9000.0, 6000.0, math.radians(90.0)), 3, math.inf, 30.0, uavs=2)]

    def survival(xy):
        seen = np.hypot(xy[:, 0] - TARGETS[2][0], xy[:, 1] - TARGETS[2][1]) <= 2500.0
        return survival_odds(0.9, np.cumsum(seen) * setup.formation.simTimeInterval)
    blind = replan(fleet, [0, 1, 2], TARGETS, demand, value, DEPOT, paths.paths, setup, CELL, 400.0)
    assert blind.routes[0].index(2) < blind.routes[0].index(1)        # the assignment's order passes it first
    aware = replan(fleet, [0, 1, 2], TARGETS, demand, value, DEPOT, paths.paths, setup, CELL, 400.0, survival=survival)
    assert aware.routes[0] == [t for t in blind.routes[0] if t != 2] and aware.dropped == {2: DROP_RISK}
    worth = [expected_value(setup, fleet[0], *r.flown[0], r.routes[0], value, survival) for r in (blind, aware)]
    assert worth[1] > worth[0]
    # a target worth its risk stays (its value times its odds above what it puts at risk)
    value_last = np.array([1.0, 1.0, 30.0])
    kept = replan(fleet, [0, 1, 2], TARGETS, demand, value_last, DEPOT, paths.paths, setup, CELL, 400.0,
                  survival=survival)
    assert sorted(kept.routes[0]) == [0, 1, 2] and not kept.dropped
