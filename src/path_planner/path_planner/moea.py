"""The multi-objective evolutionary triplet planner of thesis 3.1.1 and 4.2 (numba kernels).

State lives in arrays so that one generation is one compiled call; the Python driver in
planner.py loops over generations, reports feedback, and honours cancellation.

Chromosome: waypoints pts[:n] (cells, row/col), pts[0] = start, pts[mid] = mid,
pts[n-1] = end. Objectives: cost (eq. 3.1) and risk (eq. 3.2), both minimised."""
from collections import namedtuple

import numpy as np
from numba import njit

from .evaluate import cost_risk, first_violation, path_measures
from .repair import BASE_REPAIR_ROUNDS, repair_path

# The MOEA's state and inputs as a few named structures (numba passes named tuples of
# arrays as they are): a population or the Pareto archive (waypoint cells, lengths, mid
# indices, the five measures, cost and risk; the archive also its fill count), the triplet
# (its three cells and its repaired base path), the layers of the search window, the
# vehicle and weights, the operator settings, and the allocation-free work space.
Paths = namedtuple("Paths", "cells length mid measures objectives")
Archive = namedtuple("Archive", "cells length mid measures objectives count")
Triplet = namedtuple("Triplet", "start mid end base base_length base_mid")
Layers = namedtuple("Layers", "elevation detect kill terrain cell_size")
Vehicle = namedtuple("Vehicle", "weights limit min_leg scale")
Operators = namedtuple("Operators", "spread cells_per_point alter_cells p_ops quota explore explore_rate")
Work = namedtuple("Work", "buf_r buf_c buf_l tmp scratch repair")

# exploratory operators (PlannerSettings.EXPLORE, in that order)
EXPLORE_NONE, EXPLORE_SEGMENT_REPLACE, EXPLORE_MIGRANTS = 0, 1, 2

OP_ADD, OP_DELETE, OP_ALTER = 0, 1, 2


@njit(cache=True)
def _evaluate(P, N, MEAS, OBJ, i, elev, detect, kill, terrain, cell_size, w, buf_r, buf_c, buf_l):
    path_measures(P[i], 0, N[i] - 1, elev, detect, kill, terrain, cell_size, buf_r, buf_c, buf_l, MEAS[i])
    c, r = cost_risk(MEAS[i], w)
    OBJ[i, 0] = c
    OBJ[i, 1] = r


@njit(cache=True)
def _insert(pts, n, at, r, c):
    for k in range(n, at, -1):
        pts[k, 0] = pts[k - 1, 0]
        pts[k, 1] = pts[k - 1, 1]
    pts[at, 0] = r
    pts[at, 1] = c
    return n + 1


@njit(cache=True)
def _remove(pts, n, at):
    for k in range(at, n - 1):
        pts[k, 0] = pts[k + 1, 0]
        pts[k, 1] = pts[k + 1, 1]
    return n - 1


@njit(cache=True)
def _clip(v, lo, hi):
    return lo if v < lo else (hi if v > hi else v)


@njit(cache=True)
def _point_near_leg(pts, s, spread, rows, cols):
    """A random cell within +-spread of the midpoint of leg s."""
    mr = (pts[s, 0] + pts[s + 1, 0]) // 2 + np.random.randint(-spread, spread + 1)
    mc = (pts[s, 1] + pts[s + 1, 1]) // 2 + np.random.randint(-spread, spread + 1)
    return _clip(mr, 0, rows - 1), _clip(mc, 0, cols - 1)


@njit(cache=True)
def random_path(out, start, mid, end, base, base_n, base_mid, spread, cells_per_point, limit, min_leg,
                rows, cols):
    """A feasible initial chromosome: the (repaired) base triplet path plus random points
    near leg midpoints, about one per `cells_per_point` cells of distance. A point that
    makes the path infeasible is dropped (thesis fig. 3.4). Returns (n, mid)."""
    n = base_n
    m = base_mid
    out[:n] = base[:n]
    before = int(np.hypot(mid[0] - start[0], mid[1] - start[1]) / cells_per_point)
    after = int(np.hypot(end[0] - mid[0], end[1] - mid[1]) / cells_per_point)
    for half in range(2):
        count = before if half == 0 else after
        for _ in range(count):
            if n + 1 >= out.shape[0]:
                break
            lo = 0 if half == 0 else m
            hi = m - 1 if half == 0 else n - 2
            s = np.random.randint(lo, hi + 1)
            r, c = _point_near_leg(out, s, spread, rows, cols)
            n = _insert(out, n, s + 1, r, c)
            if half == 0:
                m += 1
            if first_violation(out, n, limit, min_leg, rows, cols) >= 0:
                n = _remove(out, n, s + 1)
                if half == 0:
                    m -= 1
    return n, m


@njit(cache=True)
def _repair_into(pts, tmp, k, m, limit, min_leg, rows, cols, scale, scratch, work):
    """Repair the candidate tmp[:k]; if it can be made feasible, it replaces pts."""
    k, m = repair_path(tmp, k, m, limit, min_leg, rows, cols, scale, scratch, work)
    if k < 0:
        return -1, -1
    pts[:k] = tmp[:k]
    return k, m


@njit(cache=True)
def mutate(pts, n, mid, op, spread, alter_cells, limit, min_leg, rows, cols, scale, tmp, scratch, work):
    """One mutation with repair on a copy; returns the new (n, mid), or (-1, -1) when the
    mutation could not be made feasible (the member is left unchanged)."""
    tmp[:n] = pts[:n]
    m = mid
    k = n
    if op == OP_ADD:
        if n + 1 >= tmp.shape[0]:
            return -1, -1
        s = np.random.randint(0, n - 1)
        r, c = _point_near_leg(tmp, s, spread, rows, cols)
        k = _insert(tmp, n, s + 1, r, c)
        if s < m:
            m += 1
    else:
        if n <= 3:
            return -1, -1
        i = np.random.randint(1, n - 1)
        if i == m:
            return -1, -1                  # start, mid and end never move
        if op == OP_DELETE:
            k = _remove(tmp, n, i)
            if i < m:
                m -= 1
        else:
            tmp[i, 0] = _clip(tmp[i, 0] + np.random.randint(-alter_cells, alter_cells + 1), 0, rows - 1)
            tmp[i, 1] = _clip(tmp[i, 1] + np.random.randint(-alter_cells, alter_cells + 1), 0, cols - 1)
    return _repair_into(pts, tmp, k, m, limit, min_leg, rows, cols, scale, scratch, work)


@njit(cache=True)
def crossover(a, ma, b, nb, mb, child, limit, min_leg, rows, cols, scale, scratch, work):
    """Midpoint crossover: a's start..mid, then b's points after its mid. Returns (n, mid)
    of the child, or (-1, -1) if it cannot be repaired."""
    n = ma + 1 + (nb - mb - 1)
    if n > child.shape[0]:
        return -1, -1
    child[:ma + 1] = a[:ma + 1]
    child[ma + 1:n] = b[mb + 1:nb]
    return repair_path(child, n, ma, limit, min_leg, rows, cols, scale, scratch, work)


@njit(cache=True)
def segment_replace(pts, n, mid, spread, limit, min_leg, rows, cols, scale, tmp, scratch, work):
    """Xiao's exploratory operator: replace the waypoints strictly between two waypoints of
    the same half (the mid is kept) by 1-3 fresh random points near their chord, scattered
    by up to half the chord's length (at least `spread` cells) so that whole
    detours, not just small moves, are tried."""
    if n < 3:
        return -1, -1
    half = np.random.randint(0, 2)
    lo, hi = (0, mid) if half == 0 else (mid, n - 1)
    if hi - lo < 1:
        return -1, -1
    i = np.random.randint(lo, hi)
    j = np.random.randint(i + 1, hi + 1)
    tmp[:i + 1] = pts[:i + 1]
    k = i + 1
    fresh = np.random.randint(1, 4)
    reach = max(spread, int(np.hypot(pts[j, 0] - pts[i, 0], pts[j, 1] - pts[i, 1]) / 2))
    for f in range(fresh):
        t = (f + 1.0) / (fresh + 1.0)
        r = int(pts[i, 0] + t * (pts[j, 0] - pts[i, 0])) + np.random.randint(-reach, reach + 1)
        c = int(pts[i, 1] + t * (pts[j, 1] - pts[i, 1])) + np.random.randint(-reach, reach + 1)
        tmp[k, 0] = _clip(r, 0, rows - 1)
        tmp[k, 1] = _clip(c, 0, cols - 1)
        k += 1
    if k + (n - j) > tmp.shape[0]:
        return -1, -1
    tmp[k:k + n - j] = pts[j:n]
    new_mid = mid if mid <= i else mid - (j - i - 1) + fresh
    return _repair_into(pts, tmp, k + n - j, new_mid, limit, min_leg, rows, cols, scale, scratch, work)


@njit(cache=True)
def dominance_rank(OBJ, count):
    """Thesis rank: how many members dominate each one (0 = non-dominated)."""
    rank = np.zeros(count, np.int64)
    for i in range(count):
        for j in range(count):
            if (OBJ[j, 0] <= OBJ[i, 0] and OBJ[j, 1] <= OBJ[i, 1]
                    and (OBJ[j, 0] < OBJ[i, 0] or OBJ[j, 1] < OBJ[i, 1])):
                rank[i] += 1
    return rank


@njit(cache=True)
def archive_add(AP, AN, AM, AMEAS, AOBJ, acount, pts, n, mid, meas, obj):
    """Add a path to the Pareto archive unless an archived one dominates or equals it;
    drop the archived paths it dominates. A full archive takes no new path."""
    count = acount[0]
    for a in range(count):
        if AOBJ[a, 0] <= obj[0] and AOBJ[a, 1] <= obj[1]:
            return
    keep = 0
    for a in range(count):
        dominated = obj[0] <= AOBJ[a, 0] and obj[1] <= AOBJ[a, 1]
        if not dominated:
            if keep != a:
                AP[keep, :AN[a]] = AP[a, :AN[a]]
                AN[keep] = AN[a]
                AM[keep] = AM[a]
                AMEAS[keep] = AMEAS[a]
                AOBJ[keep] = AOBJ[a]
            keep += 1
    count = keep
    if count < AP.shape[0]:
        AP[count, :n] = pts[:n]
        AN[count] = n
        AM[count] = mid
        AMEAS[count] = meas
        AOBJ[count] = obj
        count += 1
    acount[0] = count


@njit(cache=True)
def triplet_base(base, start, mid, end, limit, min_leg, rows, cols, scale, scratch, work):
    """The triplet start, mid, end itself, made flyable by the thorough repair, into
    `base`: every initial path and migrant grows from it. Returns (n, mid), (-1, -1) if
    it cannot be repaired."""
    base[0] = start
    base[1] = mid
    base[2] = end
    return repair_path(base, 3, 1, limit, min_leg, rows, cols, scale, scratch, work, BASE_REPAIR_ROUNDS, True)


@njit(cache=True)
def init_population(population, arch, tri, seed, layers, vehicle, ops, ws, guides, guide_n, guide_mid):
    """Seed the generator, build and evaluate the initial population: the first members
    are the feasible guide paths given (may be none), the rest thesis random paths grown
    from the repaired triplet base."""
    P, N, M, MEAS, OBJ = population
    AP, AN, AM, AMEAS, AOBJ, acount = arch
    start, mid, end, base, bn, bm = tri
    elev, detect, kill, terrain, cell_size = layers
    w, limit, min_leg, scale = vehicle
    spread, cells_per_point = ops.spread, ops.cells_per_point
    buf_r, buf_c, buf_l, scratch, work = ws.buf_r, ws.buf_c, ws.buf_l, ws.scratch, ws.repair
    np.random.seed(seed)
    rows, cols = elev.shape
    acount[0] = 0
    g = 0
    for i in range(P.shape[0]):
        placed = False
        while g < guide_n.shape[0] and not placed:
            n = guide_n[g]
            P[i, :n] = guides[g, :n]
            n, gm = repair_path(P[i], n, guide_mid[g], limit, min_leg, rows, cols, scale, scratch, work,
                                BASE_REPAIR_ROUNDS, True)
            g += 1
            if n > 0:
                N[i] = n
                M[i] = gm
                placed = True
        if not placed:
            N[i], M[i] = random_path(P[i], start, mid, end, base, bn, bm, spread, cells_per_point,
                                     limit, min_leg, rows, cols)
        _evaluate(P, N, MEAS, OBJ, i, elev, detect, kill, terrain, cell_size, w, buf_r, buf_c, buf_l)
        archive_add(AP, AN, AM, AMEAS, AOBJ, acount, P[i], N[i], M[i], MEAS[i], OBJ[i])
    return True


@njit(cache=True)
def generation(population, nxt, arch, tri, layers, vehicle, ops, ws):
    """One generation: rank, elitist quintile selection, midpoint crossover (with the
    exploratory operator for a share of the offspring), mutation of all but the best,
    evaluation, archive update. `nxt` (cells, length, mid) holds the next population."""
    P, N, M, MEAS, OBJ = population
    Q, QN, QM = nxt
    AP, AN, AM, AMEAS, AOBJ, acount = arch
    start, mid, end, base, bn, bm = tri
    elev, detect, kill, terrain, cell_size = layers
    w, limit, min_leg, scale = vehicle
    spread, cells_per_point, alter_cells, p_ops, quota, explore, explore_rate = ops
    buf_r, buf_c, buf_l, tmp, scratch, work = ws
    rows, cols = elev.shape
    pop = P.shape[0]
    rank = dominance_rank(OBJ, pop)
    # sort by rank, ties by the weighted sum cost + risk (scaled into [0, 1))
    total_obj = OBJ[:, 0] + OBJ[:, 1]
    order = np.argsort(rank + total_obj / (1.0 + np.abs(total_obj).max()))
    position = np.empty(pop, np.int64)
    position[order] = np.arange(pop)
    # elitist selection: quota[q] random members of quintile q
    selected = np.empty(pop, np.int64)
    ns = 0
    size = pop // 5
    for q in range(5):
        lo = q * size
        hi = pop if q == 4 else lo + size
        members = order[lo:hi].copy()
        np.random.shuffle(members)
        take = min(quota[q], hi - lo)
        for t in range(take):
            selected[ns] = members[t]
            ns += 1
    selected = selected[:ns]
    selected = selected[np.argsort(position[selected])]   # best first: slot 0 is not mutated
    source = np.full(pop, -1, np.int64)  # member of P a slot is an unchanged copy of (-1: new)
    for k in range(ns):
        s = selected[k]
        Q[k, :N[s]] = P[s, :N[s]]
        QN[k] = N[s]
        QM[k] = M[s]
        source[k] = s
    # offspring
    k = ns
    while k < pop:
        a = selected[np.random.randint(0, ns)]
        if explore == EXPLORE_MIGRANTS and np.random.random() < explore_rate:
            QN[k], QM[k] = random_path(Q[k], start, mid, end, base, bn, bm, spread, cells_per_point,
                                       limit, min_leg, rows, cols)
            k += 1
            continue
        Q[k, :N[a]] = P[a, :N[a]]
        QN[k] = N[a]
        QM[k] = M[a]
        if explore == EXPLORE_SEGMENT_REPLACE and np.random.random() < explore_rate:
            n2, m2 = segment_replace(Q[k], QN[k], QM[k], spread, limit, min_leg, rows, cols, scale, tmp, scratch, work)
            if n2 > 0:
                QN[k] = n2
                QM[k] = m2
            k += 1
            continue
        b = selected[np.random.randint(0, ns)]
        for child in range(2):
            if k >= pop:
                break
            x, y = (a, b) if child == 0 else (b, a)
            n2, m2 = crossover(P[x], M[x], P[y], N[y], M[y], Q[k], limit, min_leg, rows, cols, scale, scratch, work)
            if n2 < 0:
                Q[k, :N[x]] = P[x, :N[x]]
                n2, m2 = N[x], M[x]
            QN[k] = n2
            QM[k] = m2
            k += 1
    # mutation of every member but the best
    total = p_ops[0] + p_ops[1] + p_ops[2]
    for i in range(1, pop):
        u = np.random.random() * total
        op = OP_ADD if u < p_ops[0] else (OP_DELETE if u < p_ops[0] + p_ops[1] else OP_ALTER)
        n2, m2 = mutate(Q[i], QN[i], QM[i], op, spread, alter_cells, limit, min_leg, rows, cols, scale, tmp, scratch, work)
        if n2 > 0:
            QN[i] = n2
            QM[i] = m2
            source[i] = -1
    # unchanged copies keep their evaluation (already in the archive); new paths are scored
    QMEAS = MEAS.copy()
    QOBJ = OBJ.copy()
    for i in range(pop):
        if source[i] >= 0:
            QMEAS[i] = MEAS[source[i]]
            QOBJ[i] = OBJ[source[i]]
    for i in range(pop):
        P[i, :QN[i]] = Q[i, :QN[i]]
        N[i] = QN[i]
        M[i] = QM[i]
        MEAS[i] = QMEAS[i]
        OBJ[i] = QOBJ[i]
        if source[i] < 0:
            _evaluate(P, N, MEAS, OBJ, i, elev, detect, kill, terrain, cell_size, w, buf_r, buf_c, buf_l)
            archive_add(AP, AN, AM, AMEAS, AOBJ, acount, P[i], N[i], M[i], MEAS[i], OBJ[i])


@njit(cache=True)
def _weighted(pts, n, layers, w, ws, meas):
    path_measures(pts, 0, n - 1, layers.elevation, layers.detect, layers.kill, layers.terrain, layers.cell_size,
                  ws.buf_r, ws.buf_c, ws.buf_l, meas)
    c, r = cost_risk(meas, w)
    return c + r


@njit(cache=True)
def polish(pts, n, mid, layers, vehicle, ws, max_passes, reach):
    """Local search on the weighted sum cost + risk (beyond the thesis): move each free
    waypoint to a cell within `reach`, delete it, or bend a leg through a new point within
    `reach` of its midpoint, keeping a
    change only if the path stays feasible and gets cheaper. Start, mid and end stay.
    layers, vehicle, ws: the MOEA's Layers, Vehicle and Work. Returns the new (n, mid)."""
    rows, cols = layers.elevation.shape
    w, limit, min_leg, tmp = vehicle.weights, vehicle.limit, vehicle.min_leg, ws.tmp
    meas = np.zeros(5)
    best = _weighted(pts, n, layers, w, ws, meas)
    for _ in range(max_passes):
        improved = False
        # move
        for i in range(1, n - 1):
            if i == mid:
                continue
            r0 = pts[i, 0]
            c0 = pts[i, 1]
            for dr in range(-reach, reach + 1):
                for dc in range(-reach, reach + 1):
                    if dr == 0 and dc == 0:
                        continue
                    pts[i, 0] = r0 + dr
                    pts[i, 1] = c0 + dc
                    if first_violation(pts, n, limit, min_leg, rows, cols) < 0:
                        v = _weighted(pts, n, layers, w, ws, meas)
                        if v < best - 1e-9:
                            best = v
                            r0 = pts[i, 0]
                            c0 = pts[i, 1]
                            improved = True
                    pts[i, 0] = r0
                    pts[i, 1] = c0
        # delete
        i = 1
        while i < n - 1:
            if i != mid:
                tmp[:n] = pts[:n]
                k = _remove(tmp, n, i)
                if first_violation(tmp, k, limit, min_leg, rows, cols) < 0:
                    v = _weighted(tmp, k, layers, w, ws, meas)
                    if v < best - 1e-9:
                        best = v
                        pts[:k] = tmp[:k]
                        n = k
                        if i < mid:
                            mid -= 1
                        improved = True
                        continue
            i += 1
        # bend: split a leg at a point within `reach` of its midpoint
        s = 0
        while s < n - 1 and n + 1 < pts.shape[0]:
            mr = (pts[s, 0] + pts[s + 1, 0]) // 2
            mc = (pts[s, 1] + pts[s + 1, 1]) // 2
            best_dr = best_dc = -99
            for dr in range(-reach, reach + 1):
                for dc in range(-reach, reach + 1):
                    tmp[:n] = pts[:n]
                    k = _insert(tmp, n, s + 1, mr + dr, mc + dc)
                    if first_violation(tmp, k, limit, min_leg, rows, cols) < 0:
                        v = _weighted(tmp, k, layers, w, ws, meas)
                        if v < best - 1e-9:
                            best = v
                            best_dr = dr
                            best_dc = dc
            if best_dr != -99:
                n = _insert(pts, n, s + 1, mr + best_dr, mc + best_dc)
                if s < mid:
                    mid += 1
                improved = True
            s += 1
        if not improved:
            break
    return n, mid
