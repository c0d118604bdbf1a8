"""The exact reference planner: Dijkstra over (cell, heading) states (numba).

Moves go from a cell centre to a cell up to `reach` cells away along a primitive vector
(reach 2: the 8 king and 8 knight moves, 16 headings; reach 4: 48 headings), so a state's
heading is one of those directions. Consecutive moves may change heading by at most the
turn limit, measured on the true directions (as the MOEA does). The cost of a move is the
weighted sum of the same rasterised measures the MOEA uses (evaluate.leg_measures), so a
lattice path is a path the MOEA could fly, and its cost is the evaluation of that path.
The optimum over the lattice is an upper bound of the discretised problem's optimum, not a
lower one: a long straight MOEA leg crosses other cells than a chain of lattice moves, so
the benchmark compares against the best known cost (the lattice's and every run's
minimum). A triplet start -> mid -> end is solved in two phases: start -> mid for every
arrival heading, then mid -> end from those states, so the turn at the mid is constrained
too. The search is confined to the bounding box of the three points grown by `margin`
cells."""
import math

import numpy as np
from numba import njit

from terrain_server.raster import traverse


def lattice_moves(reach):
    """Primitive moves (d_row, d_col) with max(|d_row|, |d_col|) <= reach, sorted by
    heading: reach 2 gives the 16 king and knight moves, 3 gives 32 headings (largest gap
    18.4 deg, a leg between two headings at most 1.3 % longer than straight), 4 gives 48
    (14.0 deg, 0.75 %), 5 gives 80 (11.3 deg, 0.5 %)."""
    moves = [(dr, dc) for dr in range(-reach, reach + 1) for dc in range(-reach, reach + 1)
             if (dr, dc) != (0, 0) and math.gcd(dr, dc) == 1]
    moves.sort(key=lambda m: math.atan2(-m[0], m[1]) % (2 * math.pi))
    return np.array(moves, dtype=np.int64)


MOVES = lattice_moves(2)
# (d_row, d_col): row grows southward, so (-1, 2) heads east-north-east


def _turns(moves):
    """(K, K) the heading change, rad, from move k to move k2."""
    ang = np.arctan2(-moves[:, 0], moves[:, 1])
    return np.abs((ang[:, None] - ang[None, :] + np.pi) % (2 * np.pi) - np.pi)


def allowed_turns(turn_limit, moves=MOVES):
    return _turns(moves) <= turn_limit + 1e-9


def leg_transitions(turn_limit, moves, radius_cells):
    """(2K, 2K) bool: the allowed transitions between states (move k, turned b) of a vehicle
    turning on `radius_cells` (its turn radius in cells): b = 1 when the move began with a
    turn. A turn through theta takes R tan(theta / 2) of each leg it joins (the rule of
    evaluate.first_violation), so a move holds the half-arc of the turn it began with (taken
    at the limit, whatever it was: conservative) and of the turn it ends with; a move that
    went straight on holds the latter only (its run's earlier moves hold the former)."""
    K = len(moves)
    turn = _turns(moves)
    length = np.hypot(moves[:, 0], moves[:, 1])
    out = np.zeros((2 * K, 2 * K), dtype=np.bool_)
    began = radius_cells * math.tan(0.5 * min(turn_limit, 3.0))
    for b in (0, 1):
        for k in range(K):
            for k2 in range(K):
                theta = turn[k, k2]
                if theta > turn_limit + 1e-9:
                    continue
                need = b * began + radius_cells * math.tan(0.5 * theta)
                if length[k] >= need - 1e-9:
                    out[k + K * b, k2 + K * int(theta > 1e-9)] = True
    return out


@njit(cache=True)
def _move_cells(moves):
    """The cells each move crosses, as offsets from its first cell (which comes first), and
    their count: a leg from centre to centre crosses the same cells wherever it starts."""
    K = moves.shape[0]
    reach = np.abs(moves).max()
    side = 2 * reach + 1
    buf_r = np.empty(2 * side + 4, np.int64)
    buf_c = np.empty_like(buf_r)
    buf_l = np.empty(buf_r.shape[0])
    offsets = np.zeros((K, buf_r.shape[0], 2), np.int64)
    count = np.zeros(K, np.int64)
    for k in range(K):
        n = traverse(reach + 0.5, reach + 0.5, reach + moves[k, 1] + 0.5, reach - moves[k, 0] + 0.5,
                     0.0, 0.0, 1.0, side, side, buf_r, buf_c, buf_l)
        for i in range(n):
            offsets[k, i, 0] = buf_r[i] - reach
            offsets[k, i, 1] = buf_c[i] - reach
        count[k] = n
    return offsets, count


@njit(cache=True)
def _edge_costs(elev, detect, kill, terrain, cell_size, w, r0, r1, c0, c1, moves):
    """cost[r, c, k]: weighted measures (as evaluate.leg_measures counts them) of the move k
    from cell (r0 + r, c0 + c), its first cell's layer values not counted (they end the
    previous move); inf off the box."""
    H = r1 - r0
    W = c1 - c0
    K = moves.shape[0]
    offsets, count = _move_cells(moves)
    risk = np.empty((H, W))
    for r in range(H):
        for c in range(W):
            risk[r, c] = (w[2] * detect[r0 + r, c0 + c] + w[3] * kill[r0 + r, c0 + c]
                          + w[4] * terrain[r0 + r, c0 + c])
    length = np.empty(K)
    for k in range(K):
        length[k] = w[0] * cell_size * math.hypot(moves[k, 0], moves[k, 1])
    cost = np.full((H, W, K), np.inf)
    for r in range(H):
        for c in range(W):
            for k in range(K):
                rr = r + moves[k, 0]
                cc = c + moves[k, 1]
                if rr < 0 or rr >= H or cc < 0 or cc >= W:
                    continue
                climb = 0.0
                seen = 0.0
                prev = elev[r0 + r, c0 + c]
                for i in range(1, count[k]):
                    ro = r + offsets[k, i, 0]
                    co = c + offsets[k, i, 1]
                    z = elev[r0 + ro, c0 + co]
                    if z > prev:
                        climb += z - prev
                    prev = z
                    seen += risk[ro, co]
                cost[r, c, k] = length[k] + w[1] * climb + seen
    return cost


@njit(cache=True, inline="always")
def _sift_up(keys, items, pos, i):
    item = items[i]
    key = keys[i]
    while i > 0:
        parent = (i - 1) >> 1
        if keys[parent] <= key:
            break
        keys[i] = keys[parent]
        items[i] = items[parent]
        pos[items[i]] = i
        i = parent
    keys[i] = key
    items[i] = item
    pos[item] = i


@njit(cache=True)
def _push(keys, items, pos, size, item, key):
    """Insert `item` or lower its key (an indexed binary heap: each state at most once).
    Returns the new size."""
    i = pos[item]
    if i < 0:
        i = size
        size += 1
    elif keys[i] <= key:
        return size
    keys[i] = key
    items[i] = item
    _sift_up(keys, items, pos, i)
    return size


@njit(cache=True)
def _pop(keys, items, pos, size):
    """Remove the least item; returns it (the caller shrinks size by one)."""
    top = items[0]
    pos[top] = -2                       # settled
    size -= 1
    if size > 0:
        key = keys[size]
        item = items[size]
        i = 0
        while True:
            child = 2 * i + 1
            if child >= size:
                break
            if child + 1 < size and keys[child + 1] < keys[child]:
                child += 1
            if keys[child] >= key:
                break
            keys[i] = keys[child]
            items[i] = items[child]
            pos[items[i]] = i
            i = child
        keys[i] = key
        items[i] = item
        pos[item] = i
    return top


@njit(cache=True)
def _cost_to_go(edge, moves, goal_r, goal_c):
    """h[r, c]: the least cost from cell (r, c) to the goal cell over the same moves without
    the turn limit (a backward Dijkstra over cells, K times fewer states than the search).
    Every turn-limited path is one of these paths, so h is a lower bound of what is left and
    consistent (h(x) <= edge(x, k) + h(x + move k)): an exact A* heuristic; inf where the
    goal cannot be reached at all."""
    H, W, K = edge.shape
    h = np.full(H * W, np.inf)
    pos = np.full(H * W, -1, np.int64)
    keys = np.empty(H * W)
    items = np.empty(H * W, np.int64)
    goal = goal_r * W + goal_c
    h[goal] = 0.0
    size = _push(keys, items, pos, 0, goal, 0.0)
    while size > 0:
        y = _pop(keys, items, pos, size)
        size -= 1
        r = y // W
        c = y % W
        for k in range(K):
            rr = r - moves[k, 0]
            cc = c - moves[k, 1]
            if rr < 0 or rr >= H or cc < 0 or cc >= W:
                continue
            step = edge[rr, cc, k]
            x = rr * W + cc
            if step == np.inf or pos[x] == -2:
                continue
            nd = h[y] + step
            if nd < h[x]:
                h[x] = nd
                size = _push(keys, items, pos, size, x, nd)
    return h.reshape(H, W)


@njit(cache=True)
def _dijkstra(dist, pred, edge, allowed, moves, goal_r, goal_c, goal_states, heuristic):
    """Relax from every finite state of `dist` (H, W, K) until `goal_states` of the goal
    cell's states are settled (all K when the next phase starts from each of them, 1 when
    the first settled is the answer). pred holds the previous state index (-1 for a source).
    A*: states are taken in the order of dist + heuristic[cell] (_cost_to_go, consistent),
    so what is settled is still optimal; a state whose cell cannot reach the goal is never
    queued."""
    H, W, K = dist.shape
    flat = dist.reshape(-1)
    back = pred.reshape(-1)
    n_states = H * W * K
    pos = np.full(n_states, -1, np.int64)     # place in the heap; -1 never queued, -2 settled
    keys = np.empty(n_states)
    items = np.empty(n_states, np.int64)
    size = 0
    for s in range(n_states):
        if flat[s] < np.inf:
            r = s // (K * W)
            c = (s // K) % W
            if heuristic[r, c] < np.inf:
                size = _push(keys, items, pos, size, s, flat[s] + heuristic[r, c])
    goal_left = goal_states
    while size > 0:
        s = _pop(keys, items, pos, size)
        size -= 1
        d = flat[s]
        k = s % K
        c = (s // K) % W
        r = s // (K * W)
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
            if heuristic[r2, c2] == np.inf:
                continue
            s2 = (r2 * W + c2) * K + k2
            nd = d + step
            if nd < flat[s2] and pos[s2] != -2:
                flat[s2] = nd
                back[s2] = s
                size = _push(keys, items, pos, size, s2, nd + heuristic[r2, c2])


def solve_triplet(surface, s, m, e, weights, turn_limit, margin=12, reach=2, turn_radius_cells=0.0):
    """Optimal lattice path through start, mid and end cells (row, col) for the given
    weights: (weighted cost, cells (n, 2)), the cost including the start cell's layer
    values exactly as evaluate.path_measures counts them; (inf, no cells) if there is none.
    The search is confined to the bounding box of the three points grown by `margin`
    cells; moves of up to `reach` cells (lattice_moves). With turn_radius_cells (the
    vehicle's turn radius over the cell size) every leg is long enough for the turn arcs at
    its ends (leg_transitions: twice the states)."""
    rows, cols = surface.rows, surface.cols
    pts = np.array([s, m, e])
    r0 = max(0, pts[:, 0].min() - margin)
    r1 = min(rows, pts[:, 0].max() + margin + 1)
    c0 = max(0, pts[:, 1].min() - margin)
    c1 = min(cols, pts[:, 1].max() + margin + 1)
    moves = MOVES if reach == 2 else lattice_moves(reach)
    K = len(moves)
    w = weights.as_array()
    layers = (surface.elevation, surface.detect, surface.kill, surface.terrain)
    edge = _edge_costs(*layers, surface.cell_size, w, r0, r1, c0, c1, moves)
    heuristics = (_cost_to_go(edge, moves, m[0] - r0, m[1] - c0), _cost_to_go(edge, moves, e[0] - r0, e[1] - c0))
    if turn_radius_cells > 0:
        # the states (move, turned): the moves and their costs twice, the transitions of the leg rule
        allowed = leg_transitions(turn_limit, moves, turn_radius_cells)
        moves, edge = np.vstack([moves, moves]), np.concatenate([edge, edge], axis=2)
    else:
        allowed = allowed_turns(turn_limit, moves)
    first_moves = K                   # the start's moves: no turn before them
    K = len(moves)
    H, W = r1 - r0, c1 - c0
    # phase 1: start -> mid. A virtual first step from the start cell: all headings free.
    dist1 = np.full((H, W, K), np.inf)
    pred1 = np.full((H, W, K), -1, np.int64)
    sr, sc = s[0] - r0, s[1] - c0
    for k in range(first_moves):
        r2, c2 = sr + moves[k, 0], sc + moves[k, 1]
        if 0 <= r2 < H and 0 <= c2 < W and edge[sr, sc, k] < np.inf:
            dist1[r2, c2, k] = edge[sr, sc, k]
            pred1[r2, c2, k] = -2 - k                 # came straight from the start
    _dijkstra(dist1, pred1, edge, allowed, moves, m[0] - r0, m[1] - c0, K, heuristics[0])
    # phase 2: mid -> end, starting from every arrival state at the mid; the end heading
    # is free, so the first end state settled is the optimum
    dist2 = np.full((H, W, K), np.inf)
    pred2 = np.full((H, W, K), -1, np.int64)
    mr, mc = m[0] - r0, m[1] - c0
    dist2[mr, mc, :] = dist1[mr, mc, :]
    _dijkstra(dist2, pred2, edge, allowed, moves, e[0] - r0, e[1] - c0, 1, heuristics[1])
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
        r, c, k = p // (K * W), (p // K) % W, p % K
    while True:
        p = pred1[r, c, k]
        if p <= -2:
            cells.append((s[0], s[1]))
            break
        r, c, k = p // (K * W), (p // K) % W, p % K
        cells.append((r + r0, c + c0))
    return best + start_cell, np.array(cells[::-1], dtype=np.int64)
