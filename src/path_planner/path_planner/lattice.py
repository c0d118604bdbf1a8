"""The exact reference planner: Dijkstra over (cell, heading) states (numba).

Moves go from a cell centre to one of 16 neighbours (the 8 king moves and the 8 knight
moves), so a state's heading is one of 16 directions. Consecutive moves may change
heading by at most the turn limit, measured on the true directions (as the MOEA does).
The cost of a move is the weighted sum of the same rasterised measures the MOEA uses
(evaluate.leg_measures), so the optimum over this lattice is the optimum of the
discretised problem for those weights. A triplet start -> mid -> end is solved in two
phases: start -> mid for every arrival heading, then mid -> end from those states, so the
turn at the mid is constrained too. The search is confined to the bounding box of the
three points grown by `margin` cells."""
import heapq
import math

import numpy as np
from numba import njit

from .evaluate import leg_measures, new_buffers

MOVES = np.array([(0, 1), (-1, 2), (-1, 1), (-2, 1), (-1, 0), (-2, -1), (-1, -1), (-1, -2),
                  (0, -1), (1, -2), (1, -1), (2, -1), (1, 0), (2, 1), (1, 1), (1, 2)], dtype=np.int64)
# (d_row, d_col): row grows southward, so (-1, 2) heads east-north-east


def allowed_turns(turn_limit):
    ang = np.arctan2(-MOVES[:, 0], MOVES[:, 1])
    diff = np.abs((ang[:, None] - ang[None, :] + np.pi) % (2 * np.pi) - np.pi)
    return diff <= turn_limit + 1e-9


@njit(cache=True)
def _edge_costs(elev, detect, kill, terrain, cell_size, w, r0, r1, c0, c1, moves, buf_r, buf_c, buf_l):
    """cost[r, c, k]: weighted measures of the move k from cell (r0 + r, c0 + c)."""
    H = r1 - r0
    W = c1 - c0
    cost = np.full((H, W, 16), np.inf)
    out = np.zeros(5)
    for r in range(H):
        for c in range(W):
            for k in range(16):
                rr = r + moves[k, 0]
                cc = c + moves[k, 1]
                if rr < 0 or rr >= H or cc < 0 or cc >= W:
                    continue
                out[:] = 0.0
                leg_measures(r0 + r, c0 + c, r0 + rr, c0 + cc, elev, detect, kill, terrain, cell_size,
                             buf_r, buf_c, buf_l, out, True)
                cost[r, c, k] = (w[0] * out[0] + w[1] * out[1] + w[2] * out[2]
                                 + w[3] * out[3] + w[4] * out[4])
    return cost


@njit(cache=True)
def _dijkstra(dist, pred, edge, allowed, moves, goal_r, goal_c):
    """Relax from every finite state of `dist` (H, W, 16) until the goal cell's states are
    all settled. pred holds the previous state index (-1 for a source)."""
    H, W, K = dist.shape
    heap = [(0.0, np.int64(0))]
    heap.pop()
    for r in range(H):
        for c in range(W):
            for k in range(K):
                if dist[r, c, k] < np.inf:
                    heap.append((dist[r, c, k], np.int64((r * W + c) * K + k)))
    heapq.heapify(heap)
    done = np.zeros((H, W, K), np.bool_)
    goal_left = K
    while heap:
        d, s = heapq.heappop(heap)
        k = s % K
        c = (s // K) % W
        r = s // (K * W)
        if done[r, c, k]:
            continue
        done[r, c, k] = True
        if r == goal_r and c == goal_c:
            goal_left -= 1
            if goal_left == 0:
                break
        for k2 in range(K):
            if not allowed[k, k2]:
                continue
            step = edge[r, c, k2]
            if step == np.inf:
                continue
            r2 = r + moves[k2, 0]
            c2 = c + moves[k2, 1]
            nd = d + step
            if nd < dist[r2, c2, k2]:
                dist[r2, c2, k2] = nd
                pred[r2, c2, k2] = s
                heapq.heappush(heap, (nd, np.int64((r2 * W + c2) * K + k2)))


def solve_triplet(surface, s, m, e, weights, turn_limit, margin=12):
    """Optimal lattice path through start, mid and end cells (row, col) for the given
    weights. Returns (weighted cost, cells (n, 2)) where the cost includes the start
    cell's layer values, exactly as evaluate.path_measures counts them."""
    rows, cols = surface.rows, surface.cols
    pts = np.array([s, m, e])
    r0 = max(0, pts[:, 0].min() - margin)
    r1 = min(rows, pts[:, 0].max() + margin + 1)
    c0 = max(0, pts[:, 1].min() - margin)
    c1 = min(cols, pts[:, 1].max() + margin + 1)
    w = weights.as_array()
    layers = (surface.elevation, surface.detect, surface.kill, surface.terrain)
    edge = _edge_costs(*layers, surface.cell_size, w, r0, r1, c0, c1, MOVES, *new_buffers(rows, cols))
    allowed = allowed_turns(turn_limit)
    H, W = r1 - r0, c1 - c0
    # phase 1: start -> mid. A virtual first step from the start cell: all headings free.
    dist1 = np.full((H, W, 16), np.inf)
    pred1 = np.full((H, W, 16), -1, np.int64)
    sr, sc = s[0] - r0, s[1] - c0
    for k in range(16):
        r2, c2 = sr + MOVES[k, 0], sc + MOVES[k, 1]
        if 0 <= r2 < H and 0 <= c2 < W and edge[sr, sc, k] < np.inf:
            dist1[r2, c2, k] = edge[sr, sc, k]
            pred1[r2, c2, k] = -2 - k                 # came straight from the start
    _dijkstra(dist1, pred1, edge, allowed, MOVES, m[0] - r0, m[1] - c0)
    # phase 2: mid -> end, starting from every arrival state at the mid
    dist2 = np.full((H, W, 16), np.inf)
    pred2 = np.full((H, W, 16), -1, np.int64)
    mr, mc = m[0] - r0, m[1] - c0
    dist2[mr, mc, :] = dist1[mr, mc, :]
    _dijkstra(dist2, pred2, edge, allowed, MOVES, e[0] - r0, e[1] - c0)
    er, ec = e[0] - r0, e[1] - c0
    k_end = int(np.argmin(dist2[er, ec]))
    best = float(dist2[er, ec, k_end])
    if not math.isfinite(best):
        return math.inf, np.zeros((0, 2), np.int64)
    start_cell = (w[2] * surface.detect[s[0], s[1]] + w[3] * surface.kill[s[0], s[1]]
                  + w[4] * surface.terrain[s[0], s[1]])
    # walk back: phase 2 to the mid, then phase 1 to the start
    cells = []
    r, c, k = er, ec, k_end
    while True:
        cells.append((r + r0, c + c0))
        p = pred2[r, c, k]
        if p < 0:
            break
        r, c, k = p // (16 * W), (p // 16) % W, p % 16
    while True:
        p = pred1[r, c, k]
        if p <= -2:
            cells.append((s[0], s[1]))
            break
        r, c, k = p // (16 * W), (p // 16) % W, p % 16
        cells.append((r + r0, c + c0))
    return best + start_cell, np.array(cells[::-1], dtype=np.int64)
