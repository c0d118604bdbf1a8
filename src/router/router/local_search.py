"""Local search for capacitated routes (numba): relocate, swap, 2-opt within a route and
2-opt* between routes, first improvement over each customer's nearest neighbours.

Routes live in R (max_routes, n + 1): R[a, :lens[a]] are the customers of route a, the
depot (0) implicit at both ends. Works with any symmetric cost matrix D."""
import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _at(R, lens, a, i):
    return 0 if i < 0 or i >= lens[a] else R[a, i]


@njit(cache=True)
def _index(R, lens, route_of, pos_of, a):
    for i in range(lens[a]):
        route_of[R[a, i]] = a
        pos_of[R[a, i]] = i


@njit(cache=True)
def improve(R, lens, load, D, demand, capacity, neighbours, max_rounds):
    """Apply improving moves until none is left (or max_rounds sweeps). In place."""
    n = D.shape[0] - 1
    route_of = np.zeros(n + 1, np.int64)
    pos_of = np.zeros(n + 1, np.int64)
    for a in range(R.shape[0]):
        _index(R, lens, route_of, pos_of, a)
    buf = np.zeros(R.shape[1] * 2 + 2, np.int64)
    for _ in range(max_rounds):
        improved = False
        for u in range(1, n + 1):
            for k in range(neighbours.shape[1]):
                v = neighbours[u, k]
                a = route_of[u]
                i = pos_of[u]
                pu = _at(R, lens, a, i - 1)
                nu = _at(R, lens, a, i + 1)
                du = demand[u]
                if v == 0:
                    continue
                b = route_of[v]
                j = pos_of[v]
                pv = _at(R, lens, b, j - 1)
                nv = _at(R, lens, b, j + 1)
                # relocate u after v
                if v != pu and (a == b or load[b] + du <= capacity):
                    gain = D[pu, u] + D[u, nu] - D[pu, nu] + D[v, nv] - D[v, u] - D[u, nv]
                    if a == b and v == nu:
                        gain = D[pu, u] + D[v, nv] - D[pu, v] - D[u, nv]   # swap of neighbours
                    if gain > 1e-9:
                        _relocate(R, lens, load, demand, route_of, pos_of, u, v)
                        improved = True
                        continue
                # swap u and v between routes
                if a != b and load[a] - du + demand[v] <= capacity and load[b] - demand[v] + du <= capacity:
                    gain = (D[pu, u] + D[u, nu] + D[pv, v] + D[v, nv]
                            - D[pu, v] - D[v, nu] - D[pv, u] - D[u, nv])
                    if gain > 1e-9:
                        R[a, i] = v
                        R[b, j] = u
                        load[a] += demand[v] - du
                        load[b] += du - demand[v]
                        route_of[u], route_of[v] = b, a
                        pos_of[u], pos_of[v] = j, i
                        improved = True
                        continue
                if a == b:
                    # 2-opt: reverse the segment between u's successor and v
                    lo, hi = (i, j) if i < j else (j, i)
                    x, x1 = R[a, lo], _at(R, lens, a, lo + 1)
                    y, y1 = R[a, hi], _at(R, lens, a, hi + 1)
                    if hi > lo + 1:
                        gain = D[x, x1] + D[y, y1] - D[x, y] - D[x1, y1]
                        if gain > 1e-9:
                            R[a, lo + 1:hi + 1] = R[a, lo + 1:hi + 1][::-1].copy()
                            _index(R, lens, route_of, pos_of, a)
                            improved = True
                            continue
                else:
                    # 2-opt*: u's route keeps its head to u and takes v's tail from v on
                    if _two_opt_star(R, lens, load, D, demand, capacity, route_of, pos_of, a, i, b, j - 1, buf):
                        improved = True
                        continue
        if not improved:
            break


@njit(cache=True)
def _relocate(R, lens, load, demand, route_of, pos_of, u, v):
    a = route_of[u]
    i = pos_of[u]
    for k in range(i, lens[a] - 1):
        R[a, k] = R[a, k + 1]
    lens[a] -= 1
    load[a] -= demand[u]
    _index(R, lens, route_of, pos_of, a)
    b = route_of[v]
    j = pos_of[v] + 1
    for k in range(lens[b], j, -1):
        R[b, k] = R[b, k - 1]
    R[b, j] = u
    lens[b] += 1
    load[b] += demand[u]
    _index(R, lens, route_of, pos_of, b)


@njit(cache=True)
def _two_opt_star(R, lens, load, D, demand, capacity, route_of, pos_of, a, i, b, j, buf):
    """Routes a = A[:i+1] + B[j+1:], b = B[:j+1] + A[i+1:] if cheaper and within capacity."""
    head_a = 0
    for k in range(i + 1):
        head_a += demand[R[a, k]]
    head_b = 0
    for k in range(j + 1):
        head_b += demand[R[b, k]]
    new_a = head_a + (load[b] - head_b)
    new_b = head_b + (load[a] - head_a)
    if new_a > capacity or new_b > capacity:
        return False
    x, x1 = _at(R, lens, a, i), _at(R, lens, a, i + 1)
    y, y1 = _at(R, lens, b, j), _at(R, lens, b, j + 1)
    gain = D[x, x1] + D[y, y1] - D[x, y1] - D[y, x1]
    if gain <= 1e-9:
        return False
    ta = lens[a] - (i + 1)
    tb = lens[b] - (j + 1)
    buf[:ta] = R[a, i + 1:lens[a]]
    R[a, i + 1:i + 1 + tb] = R[b, j + 1:lens[b]]
    R[b, j + 1:j + 1 + ta] = buf[:ta]
    lens[a] = i + 1 + tb
    lens[b] = j + 1 + ta
    load[a] = new_a
    load[b] = new_b
    _index(R, lens, route_of, pos_of, a)
    _index(R, lens, route_of, pos_of, b)
    return True


def nearest_neighbours(D, k):
    """For each node, its k nearest customers (row 0 unused)."""
    order = np.argsort(D, axis=1)
    out = np.zeros((D.shape[0], k), np.int64)
    for u in range(1, D.shape[0]):
        row = [v for v in order[u] if v != u and v != 0][:k]
        out[u, :len(row)] = row
    return out
