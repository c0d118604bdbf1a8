"""The five measures of merit of a waypoint path, on rasterised segments (numba).

A path is an array of cells (row, col); its legs join cell centres. Every cell a leg
crosses counts once (a cell only touched at a corner does not), the joint cell of two
legs once. Measures (thesis eq. 3.3-3.5):
  path     metres of polyline
  climb    sum of positive steps of (ground + set clearance) between consecutive crossed cells
  detect   sum of the detect layer over crossed cells
  kill     sum of the kill layer over crossed cells
  terrain  sum of hideability over crossed cells
"""
import math

import numpy as np
from numba import njit

from terrain_server.raster import traverse

PATH, CLIMB, DETECT, KILL, TERRAIN = range(5)


@njit(cache=True)
def leg_measures(r0, c0, r1, c1, elev, detect, kill, terrain, cell_size, buf_r, buf_c, buf_l, out, skip_first):
    """Add the measures of the leg (r0, c0) -> (r1, c1) to `out`; the climb from the
    first cell is included. With skip_first the first cell's layer values are not added
    (it was counted as the end of the previous leg)."""
    rows, cols = elev.shape
    u0 = c0 + 0.5
    v0 = rows - r0 - 0.5
    u1 = c1 + 0.5
    v1 = rows - r1 - 0.5
    n = traverse(u0, v0, u1, v1, 0.0, 0.0, 1.0, rows, cols, buf_r, buf_c, buf_l)
    # local accumulators: the compiler keeps them in registers (`out` might alias a layer)
    climb = 0.0
    seen = 0.0
    lethal = 0.0
    exposed = 0.0
    prev = elev[buf_r[0], buf_c[0]]
    start = 1 if skip_first else 0
    for i in range(n):
        r = buf_r[i]
        c = buf_c[i]
        z = elev[r, c]
        if z > prev:
            climb += z - prev
        prev = z
        if i >= start:
            seen += detect[r, c]
            lethal += kill[r, c]
            exposed += terrain[r, c]
    out[PATH] += math.hypot(u1 - u0, v1 - v0) * cell_size
    out[CLIMB] += climb
    out[DETECT] += seen
    out[KILL] += lethal
    out[TERRAIN] += exposed


@njit(cache=True)
def path_measures(pts, first, last, elev, detect, kill, terrain, cell_size, buf_r, buf_c, buf_l, out):
    """Measures of the sub-path pts[first..last] (inclusive) into `out` (5 floats)."""
    for k in range(5):
        out[k] = 0.0
    if last == first:
        r = pts[first, 0]
        c = pts[first, 1]
        out[DETECT] = detect[r, c]
        out[KILL] = kill[r, c]
        out[TERRAIN] = terrain[r, c]
        return
    for i in range(first, last):
        leg_measures(pts[i, 0], pts[i, 1], pts[i + 1, 0], pts[i + 1, 1], elev, detect, kill, terrain,
                     cell_size, buf_r, buf_c, buf_l, out, i > first)


@njit(cache=True, inline="always")
def cost_risk(measures, w):
    """(cost, risk) of eq. 3.1 and 3.2; w = (alpha, beta, delta, lambda, omega)."""
    return (w[0] * measures[PATH] + w[1] * measures[CLIMB],
            w[2] * measures[DETECT] + w[3] * measures[KILL] + w[4] * measures[TERRAIN])


@njit(cache=True, inline="always")
def heading(r0, c0, r1, c1):
    """REP 103 heading of the leg (0 = east, counter-clockwise), radians."""
    return math.atan2(-(r1 - r0), c1 - c0)


@njit(cache=True, inline="always")
def turn_angle(h0, h1):
    d = h1 - h0
    while d > math.pi:
        d -= 2 * math.pi
    while d < -math.pi:
        d += 2 * math.pi
    return abs(d)


@njit(cache=True)
def first_violation(pts, n, turn_limit, min_leg_cells, rows, cols):
    """Index of the first waypoint that breaks a rule (off the map, a heading change above
    the limit, a leg of zero length or shorter than the turn arcs at its two ends need), or
    -1 if feasible. A coordinated turn of radius R through theta takes R tan(theta / 2) of
    each leg it joins; min_leg_cells is what a leg between two turns at the limit needs
    (VehicleModel.min_leg: 2 R tan(limit / 2)), so a leg between gentler turns, or straight
    on, needs less (a leg of one cell between two 45 degree turns of a 30 m/s vehicle at a
    90 m cell is too short; the same leg flown straight on is not)."""
    for i in range(n):
        if pts[i, 0] < 0 or pts[i, 0] >= rows or pts[i, 1] < 0 or pts[i, 1] >= cols:
            return i
    half_tan = math.tan(0.5 * min(turn_limit, 3.0))     # 3 rad: a limit of pi would make R zero
    radius = 0.5 * min_leg_cells / half_tan if half_tan > 0.0 else 0.0
    prev = 0.0
    for i in range(n - 1):
        dr = pts[i + 1, 0] - pts[i, 0]
        dc = pts[i + 1, 1] - pts[i, 1]
        leg = math.hypot(dr, dc)
        if leg == 0.0:
            return i + 1
        h = math.atan2(-dr, dc)          # one heading per leg, compared with the last
        turn_in = turn_angle(prev, h) if i > 0 else 0.0
        if turn_in > turn_limit + 1e-9:
            return i
        turn_out = 0.0                   # the turn at the leg's end (one beyond the limit is named there)
        if i + 2 < n:
            dr2 = pts[i + 2, 0] - pts[i + 1, 0]
            dc2 = pts[i + 2, 1] - pts[i + 1, 1]
            if dr2 != 0 or dc2 != 0:
                turn_out = min(turn_angle(h, math.atan2(-dr2, dc2)), turn_limit)
        if leg < radius * (math.tan(0.5 * turn_in) + math.tan(0.5 * turn_out)) - 1e-9:
            return i + 1
        prev = h
    return -1


def new_buffers(rows, cols):
    size = rows + cols + 4
    return np.empty(size, np.int64), np.empty(size, np.int64), np.empty(size, np.float64)


def surface_measures(surface, cells) -> np.ndarray:
    """(5,) the measures of a whole path of cells (n, 2) (row, col) on a problem.Surface."""
    pts = np.ascontiguousarray(cells, dtype=np.int64)
    out = np.zeros(5)
    path_measures(pts, 0, len(pts) - 1, surface.elevation, surface.detect, surface.kill, surface.terrain,
                  surface.cell_size, *new_buffers(surface.rows, surface.cols), out)
    return out
