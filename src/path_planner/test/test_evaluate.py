"""The measures of merit and the feasibility rule (evaluate.py) on layers whose answer is
worked out by hand."""
import math

import numpy as np
import pytest

from path_planner.evaluate import cost_risk, first_violation, surface_measures
from path_planner.problem import Surface, Weights

CELL = 100.0


def field(rows=10, cols=10):
    return [np.zeros((rows, cols)) for _ in range(4)]


def test_a_straight_leg_along_a_row_counts_each_cell_it_crosses_once():
    elevation, detect, kill, terrain = field()
    detect[4, 3:6] = 1.0                  # three seen cells on the row, one more off it
    detect[5, 4] = 1.0
    kill[4, 7] = 0.5
    terrain[4, :] = 2.0                   # two observers see every cell of the row
    s = Surface(elevation, detect, kill, terrain, cell_size=CELL)
    length, climb, seen, lethal, exposed = surface_measures(s, [(4, 1), (4, 8)])
    assert length == pytest.approx(700.0)           # cell centres 7 cells apart
    assert climb == 0.0
    assert seen == 3.0 and lethal == 0.5
    assert exposed == 2.0 * 8                        # cells 1..8 of the row, each once


def test_the_joint_cell_of_two_legs_counts_once_and_climb_is_the_sum_of_rises():
    elevation, detect, kill, terrain = field()
    elevation[2, 4:] = 50.0               # a step up on the first leg ...
    elevation[2:, 6] = 80.0               # ... then a ridge on the joint column, down again after
    detect[2, 6] = 1.0                    # the joint cell is seen
    s = Surface(elevation, detect, kill, terrain, cell_size=CELL)
    length, climb, seen, _, _ = surface_measures(s, [(2, 1), (2, 6), (7, 6)])
    assert length == pytest.approx(500.0 + 500.0)
    assert climb == pytest.approx(50.0 + 30.0)      # 0 -> 50 -> 80; the descents cost nothing
    assert seen == 1.0                               # the joint counted once, not per leg


def test_cost_and_risk_weigh_the_measures_as_eq_3_1_and_3_2():
    measures = np.array([1000.0, 40.0, 3.0, 2.0, 5.0])
    w = Weights(alpha=1.0, beta=2.0, delta=10.0, lambda_kill=100.0, omega=0.5)
    assert cost_risk(measures, w.as_array()) == (1000.0 + 80.0, 30.0 + 200.0 + 2.5)


@pytest.mark.parametrize("cells, first_bad", [
    ([(5, 1), (5, 5), (5, 9)], -1),                  # straight: feasible
    ([(5, 1), (5, 5), (1, 9)], -1),                  # a 45 degree turn: at the limit
    ([(5, 1), (5, 5), (1, 6)], 1),                   # about 76 degrees at waypoint 1
    ([(5, 1), (5, 5), (5, 5), (5, 9)], 2),           # a leg of zero length
    ([(5, 1), (5, 2), (5, 9)], -1),                  # a short leg flown straight on needs no turn arc
    ([(5, 1), (5, 5), (4, 6), (0, 6)], 2),           # 1.4 cells between two 45 degree turns: 2 needed
    ([(5, 1), (5, 5), (3, 7), (0, 7)], -1),          # 2.8 cells between them: enough
    ([(5, 1), (5, 5), (5, 10)], 2),                  # off the map
])
def test_feasibility_names_the_first_waypoint_that_breaks_a_rule(cells, first_bad):
    pts = np.array(cells, np.int64)
    assert first_violation(pts, len(pts), math.radians(45.0), 2.0, 10, 10) == first_bad
