"""The lattice guide of the first population (guide.py)."""

import numpy as np
from turns import LIMIT

from path_planner import lattice
from path_planner.evaluate import first_violation
from path_planner.planner import plan_triplet
from path_planner.problem import PlannerSettings, Surface, Weights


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


def test_a_coarse_guide_path_visits_the_three_points(rough):
    from path_planner.guide import coarse_guide
    cells = [np.array(rough.cell_of(*p)) for p in ((3000.0, 4000.0), (25000.0, 40000.0), (42000.0, 8000.0))]
    path, mid_at = coarse_guide(rough, *cells, Weights(), LIMIT, factor=3)
    assert tuple(path[0]) == tuple(cells[0]) and tuple(path[-1]) == tuple(cells[2])
    assert tuple(path[mid_at]) == tuple(cells[1])
    guided = plan_triplet(rough, (3000.0, 4000.0), (25000.0, 40000.0), (42000.0, 8000.0),
                          settings=PlannerSettings(guide_factor=3), seed=2)
    assert all(first_violation(p.cells, len(p.cells), LIMIT, 0.0, rough.rows, rough.cols) == -1 for p in guided.pareto)
