"""Intervisibility with hand-checkable answers."""
import numpy as np

from terrain_server import viewshed
from terrain_server.viewshed import EARTH_DIAMETER, NOT_IN_RANGE

CELL = 100.0


def masked(elev, r0, c0, eye=10.0, max_dist=5000.0, curvature=0.0):
    return viewshed.viewshed_masked_agl(np.asarray(elev, float), r0, c0, eye, max_dist, CELL, curvature)


def test_flat_terrain_every_cell_within_radius_is_visible():
    m = masked(np.zeros((101, 101)), 50, 50, max_dist=3000.0)
    rr, cc = np.mgrid[0:101, 0:101]
    inside = np.hypot(rr - 50, cc - 50) * CELL <= 3000.0
    assert np.all(m[inside] == 0.0)
    assert np.all(m[~inside] == NOT_IN_RANGE)


def test_ridge_between_radar_and_cell_masks_it():
    elev = np.zeros((41, 41))
    elev[:, 25] = 200.0                      # a north-south ridge east of the radar
    m = masked(elev, 20, 10, eye=10.0, max_dist=4000.0)
    assert m[20, 24] == 0.0                  # in front of the ridge: seen at ground level
    assert m[20, 30] > 50.0                  # behind it: masked
    assert m[20, 5] == 0.0                   # the other side is open


def test_masked_altitude_matches_the_wedge_analytic_height():
    # A wall of height H at distance a from an eye at height e; behind it, at distance d,
    # the sight line grazing the wall is at e + (H - e) * d / a.
    elev = np.zeros((3, 60))
    eye, wall_col, obs_col, H = 10.0, 10, 0, 110.0
    elev[:, wall_col] = H
    m = masked(elev, 1, obs_col, eye=eye, max_dist=6000.0)
    for col in (15, 30, 55):
        expected = eye + (H - eye) * (col - obs_col) / (wall_col - obs_col)
        assert abs(m[1, col] - expected) < 1e-6


def test_curvature_drops_a_far_target_below_the_horizon():
    # Over flat ground, the target's drop k * d^2 / D exceeds what an eye at 10 m sees.
    elev = np.zeros((3, 801))
    flat = masked(elev, 1, 0, eye=10.0, max_dist=80000.0, curvature=0.0)
    curved = masked(elev, 1, 0, eye=10.0, max_dist=80000.0, curvature=0.75)
    assert flat[1, 800] == 0.0
    assert curved[1, 800] > 0.0
    # Near the radar the drop is negligible; far cells are hidden up to some height that
    # grows with distance.
    assert curved[1, 20] == 0.0
    assert curved[1, 800] > curved[1, 600] > 0.0
    # A 4/3-earth radio horizon for eye height 10 m: sqrt(10 * D / 0.75) ~ 13 km
    horizon = np.sqrt(10.0 * EARTH_DIAMETER / 0.75)
    first_masked = np.argmax(curved[1, 1:] > 1e-9) + 1
    assert abs(first_masked * CELL - horizon) < 2 * CELL


def test_hideability_counts_observers_on_flat_ground():
    # Flat ground: every cell within R sees every other one, so the count is the disk size - 1.
    elev = np.zeros((30, 30))
    radius = 5 * CELL
    hid = viewshed.hideability(elev, radius, CELL, observer_height=2.0, clearance=50.0, curvature_coeff=0.0)
    off = np.arange(-5, 6)
    disk = int((np.hypot(off[:, None], off[None, :]) <= 5).sum())
    assert hid[15, 15] == disk - 1
    assert hid[0, 0] < hid[15, 15]           # a corner has fewer neighbours on the map


def test_hideability_is_lower_in_a_pit():
    elev = np.zeros((40, 40))
    elev[18:23, 18:23] = -300.0               # a deep narrow pit: only cells near it see inside
    hid = viewshed.hideability(elev, 8 * CELL, CELL, observer_height=2.0, clearance=30.0, curvature_coeff=0.0)
    assert hid[20, 20] < hid[5, 5] / 2


def test_observer_on_a_peak_does_not_see_the_foot_of_the_next_row():
    # The convention of GDAL <= 3.9: the cells of the adjacent rows are seen over the
    # observer's own ground, so a 100 m step down hides their ground from a 10 m mast.
    elev = np.zeros((5, 5))
    elev[2, 2] = 100.0
    m = masked(elev, 2, 2, eye=10.0, max_dist=300.0)
    assert m[2, 1] == 0.0 and m[2, 3] == 0.0          # row neighbours: seen
    assert m[1, 2] == 100.0 and m[3, 1] == 100.0      # next rows: seen from 100 m AGL up
