"""Local search that sees turns (beyond the thesis): the GVR's moves (relocate, swap, 2-opt
within a route, 2-opt* between routes) evaluated on triplet costs instead of Euclidean ones.

A route's cost is its triplets' (triplets.route_triplets: the first full, later ones half).
A triplet in the cache costs what the planner said; a missing one is estimated by a
Euclidean-plus-turn model fitted to the cache (TurnEstimate), which only ranks candidate
moves: the missing triplets of each solution's best-ranked candidates are bought with the
generation's (one purchase), and a move is applied only when its cost from bought triplets
alone improves the solution. No ROS: oracle_ga.py drives it, the router node buys."""
import math

import numpy as np

from .triplets import route_triplets


def turn_angle(points, key):
    """Heading change at the mid of triplet (start, mid, end), radians in [0, pi]; an
    out-and-back (start == end) turns pi."""
    (sx, sy), (mx, my), (ex, ey) = (points[i] for i in key)
    ax, ay, bx, by = mx - sx, my - sy, ex - mx, ey - my
    na, nb = math.hypot(ax, ay), math.hypot(bx, by)
    if key[0] == key[2] or na == 0 or nb == 0:
        return math.pi
    return math.acos(max(-1.0, min(1.0, (ax * bx + ay * by) / (na * nb))))


class TurnEstimate:
    """full ~ a |s m| + b |m e| + c turn + d, half ~ a' |m e| + c' turn + d', least squares
    over the cached triplets (planner costs); Euclidean length alone until the cache holds
    enough of them."""

    MIN_SAMPLES = 8

    def __init__(self, points):
        self.points = [tuple(map(float, p)) for p in np.asarray(points, dtype=float)]
        self.full_coef = (1.0, 1.0, 0.0, 0.0)
        self.half_coef = (1.0, 0.0, 0.0)
        self._features_of = {}
        self._costs_of = {}

    def _features(self, key):
        f = self._features_of.get(key)
        if f is None:
            s, m, e = (self.points[i] for i in key)
            f = (math.dist(s, m), math.dist(m, e), turn_angle(self.points, key))
            self._features_of[key] = f
        return f

    def fit(self, cache, limit):
        """Refit on the cache's entries below `limit` (unplannable ones are not costs)."""
        rows, full, half = [], [], []
        for key, entry in cache.entries.items():
            if entry["full"] < limit:
                rows.append(self._features(key))
                full.append(entry["full"])
                half.append(entry["half"])
        if len(rows) < self.MIN_SAMPLES:
            return
        X = np.array(rows)
        ones = np.ones(len(rows))
        self.full_coef = tuple(np.linalg.lstsq(np.column_stack((X, ones)), np.array(full), rcond=None)[0])
        self.half_coef = tuple(np.linalg.lstsq(np.column_stack((X[:, 1:], ones)), np.array(half), rcond=None)[0])
        self._costs_of = {}

    def costs(self, key):
        out = self._costs_of.get(key)
        if out is None:
            d_sm, d_me, turn = self._features(key)
            a, b, c, d = self.full_coef
            a2, c2, d2 = self.half_coef
            out = (max(a * d_sm + b * d_me + c * turn + d, 0.0), max(a2 * d_me + c2 * turn + d2, 0.0))
            self._costs_of[key] = out
        return out


class TripletCosts:
    """Route costs from the cache, with the estimate standing in for missing triplets."""

    def __init__(self, cache, estimate):
        self.cache = cache
        self.estimate = estimate
        self._memo = {}

    def route(self, route):
        """(cost, missing triplet keys) of one route; the cost is exact when none is missing."""
        route = tuple(route)
        if not route:
            return 0.0, ()
        hit = self._memo.get(route)
        if hit is not None:
            return hit
        total, missing = 0.0, []
        for k, key in enumerate(route_triplets(route)):
            entry = self.cache.get(key)
            if entry is None:
                missing.append(key)
                full, half = self.estimate.costs(key)
            else:
                full, half = entry["full"], entry["half"]
            total += full if k == 0 else half
        out = (total, tuple(missing))
        self._memo[route] = out
        return out


def candidate_moves(routes, neighbours, demand, capacity):
    """Every relocate, swap, 2-opt and 2-opt* move between a target and one of its nearest
    neighbours that keeps each route within capacity: (route indices changed, their new
    routes). A new route list may be empty (the route is dropped)."""
    where = {c: (a, i) for a, r in enumerate(routes) for i, c in enumerate(r)}
    load = [int(sum(demand[c] for c in r)) for r in routes]
    out = []
    for u, (a, i) in where.items():
        for v in neighbours[u]:
            v = int(v)
            if v == 0 or v == u or v not in where:
                continue
            b, j = where[v]
            ra, rb = routes[a], routes[b]
            if a == b:
                # relocate u after v, swap u and v, 2-opt between them (same route)
                rest = ra[:i] + ra[i + 1:]
                k = rest.index(v)
                out.append(((a,), (rest[:k + 1] + [u] + rest[k + 1:],)))
                swapped = list(ra)
                swapped[i], swapped[j] = v, u
                out.append(((a,), (swapped,)))
                lo, hi = min(i, j), max(i, j)
                if hi > lo + 1:
                    out.append(((a,), (ra[:lo + 1] + ra[lo + 1:hi + 1][::-1] + ra[hi + 1:],)))
                continue
            du, dv = demand[u], demand[v]
            if load[b] + du <= capacity:                        # relocate u after v
                out.append(((a, b), (ra[:i] + ra[i + 1:], rb[:j + 1] + [u] + rb[j + 1:])))
            if load[a] - du + dv <= capacity and load[b] - dv + du <= capacity:   # swap
                out.append(((a, b), (ra[:i] + [v] + ra[i + 1:], rb[:j] + [u] + rb[j + 1:])))
            # 2-opt*: u's route keeps its head to u and takes v's tail from v on
            new_a, new_b = ra[:i + 1] + rb[j:], rb[:j] + ra[i + 1:]
            if (sum(demand[c] for c in new_a) <= capacity and sum(demand[c] for c in new_b) <= capacity):
                out.append(((a, b), (new_a, new_b)))
    return out


def _apply(routes, changed, new):
    out = [list(r) for r in routes]
    for a, r in zip(changed, new):
        out[a] = list(r)
    return [r for r in out if r]


def proposals(routes, costs, neighbours, demand, capacity, penalty, top):
    """Missing triplets of the `top` candidate moves with the largest estimated gain (> 0)
    that need a purchase: what to buy with the generation's triplets."""
    base = sum(costs.route(r)[0] for r in routes) + penalty(routes)
    ranked = []
    for changed, new in candidate_moves(routes, neighbours, demand, capacity):
        value, missing = 0.0, []
        for r in new:
            cost, miss = costs.route(r)
            value += cost
            missing += miss
        if not missing:
            continue                      # priced exactly: descend() takes it if it improves
        kept = sum(costs.route(r)[0] for a, r in enumerate(routes) if a not in changed)
        gain = base - (kept + value + penalty(_apply(routes, changed, new)))
        if gain > 1e-9:
            ranked.append((gain, missing))
    ranked.sort(key=lambda g: -g[0])
    return list(dict.fromkeys(key for _, missing in ranked[:top] for key in missing))


def descend(routes, costs, neighbours, demand, capacity, penalty, max_rounds):
    """Best-improvement descent over moves priced from bought triplets only. Returns the
    routes and the number of moves applied."""
    routes = [list(r) for r in routes if r]
    applied = 0
    for _ in range(max_rounds):
        per_route = [costs.route(r)[0] for r in routes]
        base = sum(per_route) + penalty(routes)
        best, best_gain = None, 1e-9
        for changed, new in candidate_moves(routes, neighbours, demand, capacity):
            priced = [costs.route(r) for r in new]
            if any(miss for _, miss in priced):
                continue
            candidate = _apply(routes, changed, new)
            value = base - sum(per_route[a] for a in changed) + sum(c for c, _ in priced)
            value += penalty(candidate) - penalty(routes)
            if base - value > best_gain:
                best, best_gain = candidate, base - value
        if best is None:
            break
        routes = best
        applied += 1
    return routes, applied
