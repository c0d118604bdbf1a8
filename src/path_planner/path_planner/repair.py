"""The modified convex hull repair of thesis appendix A (numba).

A waypoint whose heading change exceeds the limit is kept, and an octagon of waypoints is
placed on the inside of the turn with that waypoint as the vertex facing out of the turn;
the path then follows the convex hull of {previous point, octagon, next point} from the
previous point to the next one, through the waypoint. Every hull vertex turns by at most
the octagon's exterior angle, 45 degrees."""
import math

import numpy as np
from numba import njit

from .evaluate import first_violation, heading, turn_angle

# Appendix A octagon, (x east, y north) offsets from vertex 0, in cells
OCT_X = np.array([0, -1, -2, -3, -3, -2, -1, 0], dtype=np.int64)
OCT_Y = np.array([0, 1, 1, 0, -1, -2, -2, -1], dtype=np.int64)
REPAIR_ROUNDS = 3   # sharp turns repaired per operator call; a path needing more is given up
BASE_REPAIR_ROUNDS = 16   # the triplet itself gets more: it must be made flyable if at all possible


@njit(cache=True)
def _cross(ox, oy, ax, ay, bx, by):
    return (ax - ox) * (by - oy) - (ay - oy) * (bx - ox)


@njit(cache=True)
def _hull(xs, ys, order, hull):
    """Convex hull of the points, counter-clockwise, collinear points dropped: writes
    point indices into `hull` and returns their count. No allocation (hot path)."""
    n = xs.shape[0]
    for i in range(n):                     # insertion sort by (x, y)
        order[i] = i
        j = i
        while j > 0 and (xs[order[j - 1]] > xs[order[j]] or
                         (xs[order[j - 1]] == xs[order[j]] and ys[order[j - 1]] > ys[order[j]])):
            order[j - 1], order[j] = order[j], order[j - 1]
            j -= 1
    k = 0
    for t in range(n):
        idx = order[t]
        while k >= 2 and _cross(xs[hull[k - 2]], ys[hull[k - 2]], xs[hull[k - 1]], ys[hull[k - 1]], xs[idx], ys[idx]) <= 0:
            k -= 1
        hull[k] = idx
        k += 1
    lower = k + 1
    for j in range(n - 2, -1, -1):
        idx = order[j]
        while k >= lower and _cross(xs[hull[k - 2]], ys[hull[k - 2]], xs[hull[k - 1]], ys[hull[k - 1]], xs[idx], ys[idx]) <= 0:
            k -= 1
        hull[k] = idx
        k += 1
    return k - 1


WORK_SIZE = 80   # int64 workspace of one repair: points, sort order, hull, route


def new_work():
    return np.empty(WORK_SIZE, np.int64)


@njit(cache=True)
def corner_route(pr, pc, mr, mc, nr, nc, scale, out_r, out_c, work, thorough=False):
    """Waypoints from P (previous) through M to N (next) around the octagon, P and N
    included, into out_*; returns (count, index of M in it), or (-1, -1) if P or N lie
    inside the hull (too close to M for the octagon)."""
    # cells (row, col) -> x east, y north
    px, py, mx, my, nx, ny = pc, -pr, mc, -mr, nc, -nr
    ax, ay = px - mx, py - my
    bx, by = nx - mx, ny - my
    la = math.hypot(ax, ay)
    lb = math.hypot(bx, by)
    if la == 0 or lb == 0:
        return -1, -1
    # inside of the turn: between the directions to P and to N; the octagon goes there
    ix = ax / la + bx / lb
    iy = ay / la + by / lb
    if math.hypot(ix, iy) < 1e-9:       # no turn at all
        ix, iy = -ay / la, ax / la
    # score the 8 placements (M on vertex v) by how well the octagon sits inside the turn;
    # the best one fails when P or N lies within the octagon: `thorough` then tries the
    # others, best first (for the triplet itself; the operators just give up, it is cheaper)
    scores = np.empty(8) if thorough else np.empty(0)
    best, best_score = 0, -1e18
    for v in range(8):
        cx = 0.0
        cy = 0.0
        for j in range(8):
            cx += (OCT_X[j] - OCT_X[v]) * scale
            cy += (OCT_Y[j] - OCT_Y[v]) * scale
        score = (cx * ix + cy * iy) / max(math.hypot(cx, cy), 1e-12)
        if thorough:
            scores[v] = -score
        if score > best_score:
            best, best_score = v, score
    order = np.argsort(scores) if thorough else np.array([best])
    xs = work[0:10]
    ys = work[10:20]
    hull = work[30:51]
    for best in order:
        xs[0], ys[0], xs[1], ys[1] = px, py, nx, ny
        for j in range(8):
            xs[2 + j] = mx + (OCT_X[j] - OCT_X[best]) * scale
            ys[2 + j] = my + (OCT_Y[j] - OCT_Y[best]) * scale
        h = _hull(xs, ys, work[20:30], hull)
        ip = ipn = im = -1
        for k in range(h):
            if hull[k] == 0:
                ip = k
            elif hull[k] == 1:
                ipn = k
            elif hull[k] == 2 + best:
                im = k
        if ip >= 0 and ipn >= 0 and im >= 0:
            break
    if ip < 0 or ipn < 0 or im < 0:
        return -1, -1
    # walk from P towards N in the direction that meets M first
    for step in (1, -1):
        k = ip
        seen_m = False
        while k != ipn:
            k = (k + step) % h
            if k == im:
                seen_m = True
        if seen_m:
            break
    count = 0
    mid_at = -1
    k = ip
    while True:
        idx = hull[k]
        out_r[count] = -ys[idx]
        out_c[count] = xs[idx]
        if idx == 2 + best:
            mid_at = count
        count += 1
        if k == ipn:
            break
        k = (k + step) % h
    return count, mid_at


@njit(cache=True)
def repair_path(pts, n, mid, turn_limit, min_leg_cells, rows, cols, scale, scratch, work, rounds=REPAIR_ROUNDS,
                thorough=False):
    """Repair every sharp turn of pts[:n] in place. Returns (n, mid) after repair, or
    (-1, -1) if the path cannot be made feasible (the caller then undoes its change).
    `thorough` (for the triplet itself) tries every octagon placement and steps aside
    before a full reversal; the operators run without it, since they can simply fail."""
    cap = pts.shape[0]
    out_r = work[51:61]
    out_c = work[61:71]
    for _ in range(rounds):
        v = first_violation(pts, n, turn_limit, min_leg_cells, rows, cols)
        if v < 0:
            return n, mid
        if v == 0 or v == n - 1:
            return -1, -1
        h0 = heading(pts[v - 1, 0], pts[v - 1, 1], pts[v, 0], pts[v, 1])
        h1 = heading(pts[v, 0], pts[v, 1], pts[v + 1, 0], pts[v + 1, 1])
        if turn_angle(h0, h1) <= turn_limit + 1e-9:
            return -1, -1                 # not a turn problem (a short leg or off the map)
        count, m_at = corner_route(pts[v - 1, 0], pts[v - 1, 1], pts[v, 0], pts[v, 1],
                                   pts[v + 1, 0], pts[v + 1, 1], scale, out_r, out_c, work, thorough)
        if count < 0 and not thorough:
            return -1, -1
        if count < 0:
            # P or N lies in line with the turn (a full reversal): no octagon places all three
            # on its hull. Step aside first: a point 2 octagons to the left of the inbound leg,
            # whose own turn the next round repairs.
            dr = pts[v, 0] - pts[v - 1, 0]
            dc = pts[v, 1] - pts[v - 1, 1]
            norm = math.hypot(dr, dc)
            if n + 1 > cap or norm == 0.0:
                return -1, -1
            side_r = pts[v, 0] - int(round(2 * 3 * scale * dc / norm))
            side_c = pts[v, 1] + int(round(2 * 3 * scale * dr / norm))
            for k in range(n, v + 1, -1):
                pts[k] = pts[k - 1]
            pts[v + 1, 0] = side_r
            pts[v + 1, 1] = side_c
            n += 1
            if v < mid:
                mid += 1
            continue
        if n - 3 + count > cap:
            return -1, -1
        # pts[v-1 .. v+1] becomes out[0 .. count-1]
        tail = n - (v + 2)
        scratch[:tail] = pts[v + 2:n]
        for k in range(count):
            pts[v - 1 + k, 0] = out_r[k]
            pts[v - 1 + k, 1] = out_c[k]
        pts[v - 1 + count:v - 1 + count + tail] = scratch[:tail]
        if v == mid:
            mid = v - 1 + m_at
        elif v < mid:
            mid += count - 3
        n = n - 3 + count
    if first_violation(pts, n, turn_limit, min_leg_cells, rows, cols) < 0:
        return n, mid
    return -1, -1
