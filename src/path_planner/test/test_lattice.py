"""The exact lattice reference (lattice.py): its optimum is the evaluation of its own path,
more headings never cost more, flat ground is the straight line."""

import math

import numpy as np
import pytest
from turns import LIMIT, turns

from path_planner import lattice
from path_planner.evaluate import cost_risk, first_violation, new_buffers, path_measures
from path_planner.planner import plan_triplet
from path_planner.problem import Surface, Weights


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


def test_lattice_on_flat_ground_is_the_straight_line():
    flat = Surface(*(np.zeros((20, 20)) for _ in range(4)), cell_size=100.0)
    best, path = lattice.solve_triplet(flat, np.array([10, 2]), np.array([10, 10]), np.array([10, 18]),
                                       Weights(alpha=1.0, beta=0, delta=0, lambda_kill=0, omega=0), LIMIT)
    assert best == pytest.approx(1600.0)


def test_with_a_turn_radius_every_leg_holds_its_turn_arcs(rough):
    """A vehicle turning on 1.2 cells (30 m/s at 40 deg bank on a 90 m grid): a one-cell leg
    between two 45 degree turns is too short for it. The lattice with that radius never flies
    one, by the same rule as the MOEA's (evaluate.first_violation); it may cost more, never less."""
    cells = [np.array(rough.cell_of(*p)) for p in ((3000.0, 4000.0), (25000.0, 40000.0), (42000.0, 8000.0))]
    radius = 1.21
    min_leg = 2 * radius * math.tan(0.5 * LIMIT)
    free, free_path = lattice.solve_triplet(rough, *cells, Weights(), LIMIT, reach=1)
    held, path = lattice.solve_triplet(rough, *cells, Weights(), LIMIT, reach=1, turn_radius_cells=radius)
    assert first_violation(free_path, len(free_path), LIMIT, min_leg, rough.rows, rough.cols) >= 0   # the case matters
    assert first_violation(path, len(path), LIMIT, min_leg, rough.rows, rough.cols) == -1
    assert held >= free - 1e-9
    assert lattice.solve_triplet(rough, *cells, Weights(), LIMIT, reach=1, turn_radius_cells=0.5)[0] == \
        pytest.approx(free)      # a tight radius changes nothing: every leg of a cell is long enough
