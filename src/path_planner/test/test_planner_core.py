"""The planner core where the answer is known."""
import math

import numpy as np
import pytest

from path_planner import lattice
from path_planner.config import planner_config
from path_planner.evaluate import cost_risk, first_violation, heading, new_buffers, path_measures, turn_angle
from path_planner.planner import plan_triplet
from path_planner.problem import PlannerSettings, PlanningError, Surface, VehicleModel, Weights
from path_planner.repair import new_work, repair_path
from terrain_server.dem import FEET, plateau_test_points, synthetic_fractal, synthetic_plateaus
from terrain_server.layers import LayerParams, compute_layers
from terrain_server.threats import parse_threats

LIMIT = math.radians(45)


def turns(cells):
    return [math.degrees(turn_angle(heading(*cells[i - 1], *cells[i]), heading(*cells[i], *cells[i + 1])))
            for i in range(1, len(cells) - 1)]


@pytest.fixture(scope="module")
def plateaus():
    terrain = synthetic_plateaus(60, 60, 750.0)
    layers = compute_layers(terrain, [], LayerParams(hideability_radius=3000.0))
    return Surface.from_layers(layers), plateau_test_points(terrain.grid)


@pytest.fixture(scope="module")
def rough():
    terrain = synthetic_fractal(60, 60, 750.0, 800.0, 200.0, seed=3)
    threats = parse_threats([dict(name="a", x=22000.0, y=25000.0, antenna_height=10.0, detect_radius=10000.0,
                                  kill_radius=5000.0, lethality=0.7)], terrain.grid)
    return Surface.from_layers(compute_layers(terrain, threats, LayerParams(hideability_radius=3000.0)))


def test_sharp_turn_at_the_mid_is_repaired_into_legal_steps():
    # appendix A: a 150 degree turn at the mid becomes a series of turns of at most 45
    pts = np.zeros((32, 2), np.int64)
    pts[:3] = [(30, 5), (30, 25), (30 + 10, 25 - round(20 * math.cos(math.radians(30))))]
    assert turns(pts[:3])[0] > 140
    start, end = tuple(pts[0]), tuple(pts[2])
    n, mid = repair_path(pts, 3, 1, LIMIT, 1.0, 60, 60, 1, np.zeros_like(pts), new_work())
    assert n > 3
    assert tuple(pts[mid]) == (30, 25)                       # the mid is still visited
    assert max(turns(pts[:n])) <= 45 + 1e-9
    assert tuple(pts[0]) == start and tuple(pts[n - 1]) == end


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


def test_the_exact_lattice_cost_is_the_evaluation_of_its_own_path(rough):
    cells = [np.array(rough.cell_of(*p)) for p in ((3000.0, 4000.0), (25000.0, 40000.0), (42000.0, 8000.0))]
    weights = Weights()
    best, path = lattice.solve_triplet(rough, *cells, weights, LIMIT)
    out = np.zeros(5)
    path_measures(path, 0, len(path) - 1, rough.elevation, rough.detect, rough.kill, rough.terrain,
                  rough.cell_size, *new_buffers(rough.rows, rough.cols), out)
    cost, risk = cost_risk(out, weights.as_array())
    assert cost + risk == pytest.approx(best, rel=1e-12)
    assert max(turns(path)) <= 45 + 1e-9
    assert any((path == cells[1]).all(axis=1))
    # the MOEA's best is close to the optimum of the discretised problem
    moea = plan_triplet(rough, (3000.0, 4000.0), (25000.0, 40000.0), (42000.0, 8000.0), weights, seed=1)
    assert moea.full_cost < 1.10 * best


def test_more_lattice_headings_never_cost_more(rough):
    """Reach 4's moves and turns contain reach 2's, which contain reach 1's: the optimum can
    only fall, and each optimum is the evaluation of its own path."""
    cells = [np.array(rough.cell_of(*p)) for p in ((3000.0, 4000.0), (25000.0, 40000.0), (42000.0, 8000.0))]
    weights = Weights()
    costs = []
    for reach in (1, 2, 4):
        best, path = lattice.solve_triplet(rough, *cells, weights, LIMIT, reach=reach)
        out = np.zeros(5)
        path_measures(path, 0, len(path) - 1, rough.elevation, rough.detect, rough.kill, rough.terrain,
                      rough.cell_size, *new_buffers(rough.rows, rough.cols), out)
        assert sum(cost_risk(out, weights.as_array())) == pytest.approx(best, rel=1e-12)
        assert first_violation(path, len(path), LIMIT, 0.0, rough.rows, rough.cols) == -1
        costs.append(best)
    assert costs[2] <= costs[1] <= costs[0]
    assert len(lattice.lattice_moves(1)) == 8 and len(lattice.lattice_moves(4)) == 48


def test_the_guide_finds_the_gap_in_a_seen_band_that_the_thesis_operators_miss():
    """A band of seen cells 9 cells wide across the start -> mid leg, with a gap 18 cells
    off the straight line: the route class the MOEA alone never holds (its paths start
    within +-5 cells of the legs). The guided default goes through the gap."""
    n = 60
    detect = np.zeros((n, n))
    detect[:, 12:21] = 1.0
    detect[19:23, 12:21] = 0.0
    band = Surface(np.zeros((n, n)), detect, np.zeros((n, n)), np.zeros((n, n)), cell_size=100.0)
    points = [band.centre_of(40, 4), band.centre_of(40, 30), band.centre_of(30, 55)]
    best, _ = lattice.solve_triplet(band, *[np.array(band.cell_of(*p)) for p in points], Weights(), LIMIT, margin=40)
    guided = plan_triplet(band, *points, Weights(), seed=1)
    assert guided.full_cost <= 1.0 * best
    assert guided.chosen.measures[2] == 0                      # no seen cell crossed
    alone = plan_triplet(band, *points, Weights(), settings=PlannerSettings(guide_factor=0), seed=1)
    assert alone.full_cost > 1.5 * best    # proof the scenario needs the guide: unguided it goes straight through


def test_lattice_on_flat_ground_is_the_straight_line():
    flat = Surface(*(np.zeros((20, 20)) for _ in range(4)), cell_size=100.0)
    best, path = lattice.solve_triplet(flat, np.array([10, 2]), np.array([10, 10]), np.array([10, 18]),
                                       Weights(alpha=1.0, beta=0, delta=0, lambda_kill=0, omega=0), LIMIT)
    assert best == pytest.approx(1600.0)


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


def test_vehicle_model_derives_the_minimum_leg_from_turn_radius():
    v = VehicleModel(speed=25.0, max_bank=math.radians(40.0), turn_limit=math.radians(45.0))
    assert v.turn_radius == pytest.approx(25.0 ** 2 / (9.80665 * math.tan(math.radians(40.0))))
    assert v.min_leg == pytest.approx(2 * v.turn_radius * math.tan(math.radians(22.5)))


def test_cancellation_stops_the_run(rough):
    points = ((3000.0, 4000.0), (25000.0, 40000.0), (42000.0, 8000.0))
    seen = []
    with pytest.raises(PlanningError, match="cancelled after 3 generations"):
        plan_triplet(rough, *points, feedback=lambda g, *rest: seen.append(g), cancelled=lambda: len(seen) >= 3)


def test_a_coarse_guide_path_visits_the_three_points(rough):
    from path_planner.guide import coarse_guide
    cells = [np.array(rough.cell_of(*p)) for p in ((3000.0, 4000.0), (25000.0, 40000.0), (42000.0, 8000.0))]
    path, mid_at = coarse_guide(rough, *cells, Weights(), LIMIT, factor=3)
    assert tuple(path[0]) == tuple(cells[0]) and tuple(path[-1]) == tuple(cells[2])
    assert tuple(path[mid_at]) == tuple(cells[1])
    guided = plan_triplet(rough, (3000.0, 4000.0), (25000.0, 40000.0), (42000.0, 8000.0),
                          settings=PlannerSettings(guide_factor=3), seed=2)
    assert all(first_violation(p.cells, len(p.cells), LIMIT, 0.0, rough.rows, rough.cols) == -1 for p in guided.pareto)


def test_a_full_reversal_and_a_hairpin_next_to_the_mid_are_repaired():
    # end straight back past the start (P on the segment M..N), and an end 3 cells from the mid
    for triplet in ([(65, 54), (74, 54), (50, 54)], [(107, 12), (62, 48), (65, 45)]):
        pts = np.zeros((40, 2), np.int64)
        pts[:3] = triplet
        n, mid = repair_path(pts, 3, 1, LIMIT, 0.1, 120, 120, 1, np.zeros_like(pts), new_work(), 16, True)
        assert n > 3, triplet
        assert tuple(pts[mid]) == triplet[1] and tuple(pts[0]) == triplet[0] and tuple(pts[n - 1]) == triplet[2]
        assert max(turns(pts[:n])) <= 45 + 1e-9
