"""The planner's driver (planner.py) where the answer is known: the plateau test, seeds, out and back, refusals, cancellation."""
import math

import numpy as np
import pytest
from turns import LIMIT, turns

from path_planner.config import planner_config
from path_planner.evaluate import first_violation
from path_planner.planner import plan_triplet
from path_planner.problem import PlannerSettings, PlanningError, VehicleModel, Weights
from terrain_server.dem import FEET


def test_plateau_test_avoids_both_blocks_without_climbing(plateaus):
    # thesis 5.1.1: climb weight high, distance weight low -> no climb, both blocks avoided
    # Crossing a block costs its full height wherever it is crossed: the climb landscape
    # has no gradient, and only a whole detour pays. Exploration finds it; the rate used
    # here (0.3) succeeds on 30 of 30 seeds, the default 0.1 on 27 (benchmarks/RESULTS.md).
    surface, points = plateaus
    weights = Weights(alpha=0.001, beta=100.0, delta=0.0, lambda_kill=0.0, omega=0.0)
    explore = PlannerSettings(explore="segment_replace", explore_rate=0.3)
    for seed in range(1, 6):
        result = plan_triplet(surface, *points, weights, settings=explore, seed=seed)
        assert result.chosen.measures[1] == 0.0, f"seed {seed} climbs"
        high = [surface.elevation[r, c] for r, c in result.chosen.cells]
        assert max(high) == pytest.approx(100 * FEET)
        # no crossed cell is a block either (not just the waypoints)
        straight = plan_triplet(surface, *points, Weights(alpha=1.0, beta=0.0, delta=0.0, lambda_kill=0.0, omega=0.0),
                                seed=seed)
        assert straight.chosen.measures[1] > 0            # the shortest path would climb both
        assert result.chosen.measures[0] > straight.chosen.measures[0]


def test_same_seed_same_result_and_every_path_is_feasible(rough):
    points = ((3000.0, 4000.0), (25000.0, 40000.0), (42000.0, 8000.0))
    a = plan_triplet(rough, *points, seed=7)
    b = plan_triplet(rough, *points, seed=7)
    c = plan_triplet(rough, *points, seed=8)
    assert np.array_equal(a.chosen.cells, b.chosen.cells) and a.full_cost == b.full_cost
    assert [p.cost for p in a.pareto] == [p.cost for p in b.pareto]
    assert not (np.array_equal(a.chosen.cells, c.chosen.cells) and a.full_cost == c.full_cost)
    for p in a.pareto + c.pareto:
        assert first_violation(p.cells, len(p.cells), LIMIT, 0.0, rough.rows, rough.cols) == -1
        assert max(turns(p.cells), default=0) <= 45 + 1e-9
    # the archive is a front: sorted by cost, risk strictly falls
    risks = [p.risk for p in a.pareto]
    assert all(r1 > r2 for r1, r2 in zip(risks, risks[1:]))
    # half cost is the mid-to-end part of the full cost
    assert 0 < a.half_cost < a.full_cost


@pytest.mark.parametrize("points, message", [
    (((1000.0, 1000.0), (1100.0, 1100.0), (30000.0, 1000.0)), "start and mid fall in the same cell"),
    (((1000.0, 1000.0), (20000.0, 20000.0), (-5.0, 1000.0)), "off the map"),
    (((float("nan"), 1000.0), (20000.0, 20000.0), (30000.0, 1000.0)), "must be finite"),
])
def test_bad_points_are_named(rough, points, message):
    with pytest.raises(PlanningError, match=message):
        plan_triplet(rough, *points)


def test_out_and_back_turns_round_within_the_turn_limit(rough):
    # a one-target route (depot, target, depot): start == end, planned, not refused
    depot, target = (6000.0, 6000.0), (30000.0, 20000.0)
    result = plan_triplet(rough, depot, target, depot, seed=2)
    for path in [result.chosen] + result.pareto:
        cells = path.cells
        assert (cells[0] == cells[-1]).all() and (cells[path.mid_index] == rough.cell_of(*target)).all()
        assert max(turns(cells)) <= 45 + 1e-9
        assert first_violation(cells, len(cells), LIMIT, VehicleModel().min_leg / rough.cell_size,
                               rough.rows, rough.cols) < 0
    assert 0 < result.half_cost < result.full_cost and 0 <= result.half_risk <= result.risk


def test_bad_settings_are_named(rough):
    points = ((3000.0, 4000.0), (25000.0, 40000.0), (42000.0, 8000.0))
    with pytest.raises(PlanningError, match="population"):
        plan_triplet(rough, *points, settings=PlannerSettings(population=2))
    with pytest.raises(PlanningError, match="generations"):
        plan_triplet(rough, *points, settings=PlannerSettings(generations=0))
    with pytest.raises(PlanningError, match="weights.alpha"):
        plan_triplet(rough, *points, weights=Weights(alpha=-1.0))
    with pytest.raises(PlanningError, match="turn_limit"):
        plan_triplet(rough, *points, vehicle=VehicleModel(turn_limit=0.0))
    with pytest.raises(PlanningError, match="guide: factor in"):
        plan_triplet(rough, *points, settings=PlannerSettings(guide_reach=0))
    with pytest.raises(PlanningError, match="knee_guides"):
        plan_triplet(rough, *points, settings=PlannerSettings(knee_guides=(0.1, -0.1)))


def test_a_turn_limit_below_45_degrees_is_refused_with_the_reason(rough):
    """The repair's octagon turns 45 deg per vertex: a sharper vehicle limit cannot be met,
    and saying so beats the misleading 'cannot be repaired within the map'."""
    points = ((3000.0, 4000.0), (25000.0, 40000.0), (42000.0, 8000.0))
    with pytest.raises(PlanningError, match="30 deg is below the 45 deg the planner supports"):
        plan_triplet(rough, *points, vehicle=VehicleModel(turn_limit=math.radians(30.0)))
    with pytest.raises(PlanningError, match="turn_limit_deg|below the 45 deg"):
        planner_config({"turn_limit_deg": 40.0})


def test_cancellation_stops_the_run(rough):
    points = ((3000.0, 4000.0), (25000.0, 40000.0), (42000.0, 8000.0))
    seen = []
    with pytest.raises(PlanningError, match="cancelled after 3 generations"):
        plan_triplet(rough, *points, feedback=lambda g, *rest: seen.append(g), cancelled=lambda: len(seen) >= 3)
