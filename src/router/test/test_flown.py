"""Measures of flown tracks: metres flown, climb and the layers of every cell entered."""
import numpy as np

from path_planner.problem import Surface, Weights
from router.flown import flown_cost, track_measures


def surface():
    rows = cols = 10
    elevation = np.zeros((rows, cols))
    elevation[:, 5:] = 30.0                          # a 30 m step up at column 5
    detect = np.zeros((rows, cols))
    detect[4, :] = 1.0                               # row 4 (y in [500, 600) m) is seen
    return Surface(elevation, detect, np.zeros((rows, cols)), np.zeros((rows, cols)), 100.0)


def test_a_track_along_a_seen_row_counts_every_cell_entered_once_and_the_climb():
    x = np.arange(50.0, 951.0, 10.0)                 # 10 m steps, west to east along row 4
    xy = np.zeros((len(x), 2, 2))
    xy[:, 0, 0], xy[:, 0, 1] = x, 550.0
    xy[:, 1, 0], xy[:, 1, 1] = x, 150.0              # row 8: not seen
    alive = np.ones((len(x), 2), dtype=bool)
    alive[len(x) // 2:, 1] = False                   # the second UAV is lost half-way
    meas = track_measures(xy, alive, surface())
    assert np.isclose(meas[0, 0], 900.0) and meas[0, 1] == 30.0 and meas[0, 2] == 10.0
    assert np.isclose(meas[1, 0], 440.0) and meas[1, 2] == 0.0 and meas[1, 1] == 0.0
    cost, per = flown_cost(xy, alive, np.array([0, 1]), surface(), Weights(1.0, 1.0, 1000.0, 3000.0, 1.0))
    assert np.isclose(per[0], 900.0 + 30.0 + 10 * 1000.0) and np.isclose(per[1], 440.0)
    assert np.isclose(cost, per[0] + per[1])


def test_a_sub_swarm_is_charged_the_mean_of_its_uavs():
    xy = np.zeros((3, 2, 2))
    xy[:, 0, 0] = [50.0, 150.0, 250.0]
    xy[:, 1, 0] = [50.0, 350.0, 650.0]
    xy[:, :, 1] = 150.0
    alive = np.ones((3, 2), dtype=bool)
    _, per = flown_cost(xy, alive, np.array([0, 0]), surface(), Weights(1.0, 0.0, 0.0, 0.0, 0.0))
    assert np.isclose(per[0], (200.0 + 600.0) / 2)
