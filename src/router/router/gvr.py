"""Genetic Vehicle Representation router (thesis 2.2.2), memetic: every child is improved
by local search. Routes are lists of targets with the depot implicit; the number of routes
is free up to `max_routes` (the fleet: a mission's sub-swarms, CVRPLIB's k); capacity and
the fleet are restored by a repair operator, and a fleet the repair could not meet is paid
for in the fitness. Costs come from an oracle (a symmetric
matrix for the Euclidean case). Seeded and reproducible for a given number of generations;
with a time limit, the generation count depends on the machine."""
import time
from dataclasses import dataclass, field

import numpy as np

from .local_search import improve, nearest_neighbours

FLEET_PENALTY = 1e9     # fitness added per route beyond max_routes (only when repair failed)


@dataclass
class GvrSettings:
    population: int = 30
    p_swap: float = 0.2           # mutation probabilities (thesis 2.2.2)
    p_inversion: float = 0.2
    p_displacement: float = 0.2
    p_insertion: float = 0.2
    neighbours: int = 20          # local search candidate list size
    ls_rounds: int = 50


@dataclass
class Solution:
    routes: list                  # lists of customer indices (1..n)
    cost: float

    def copy(self):
        return Solution([list(r) for r in self.routes], self.cost)


@dataclass
class RouterResult:
    best: Solution
    generations: int
    time_s: float
    history: list = field(default_factory=list)


class Gvr:
    def __init__(self, D, demand, capacity, settings=None, seed=1, max_routes=None, apart=()):
        settings = GvrSettings() if settings is None else settings
        self.D = np.ascontiguousarray(D, dtype=np.float64)
        self.demand = np.asarray(demand, dtype=np.int64)
        self.capacity = int(capacity)
        self.max_routes = max_routes
        self.apart = frozenset(int(c) for c in apart)     # customers that must be on different routes
        if max_routes is not None and int(self.demand.sum()) > self.capacity * max_routes:
            raise ValueError(f"total demand {int(self.demand.sum())} exceeds {max_routes} vehicles x "
                             f"capacity {self.capacity}")
        self.n = len(demand) - 1
        self.s = settings
        self.rng = np.random.default_rng(seed)
        self.nb = nearest_neighbours(self.D, min(settings.neighbours, self.n - 1))

    # --- evaluation ----------------------------------------------------------------
    def cost(self, routes):
        D = self.D
        total = self.fleet_penalty(routes)
        for r in routes:
            if r:
                total += D[0, r[0]] + D[r[-1], 0] + sum(D[a, b] for a, b in zip(r, r[1:]))
        return total

    def fleet_penalty(self, routes):
        """FLEET_PENALTY per route beyond max_routes and per customer of `apart` sharing a
        route with another (time on target times one target per sub-swarm)."""
        extra = len([r for r in routes if r]) - self.max_routes if self.max_routes is not None else 0
        shared = sum(max(0, len(self.apart.intersection(r)) - 1) for r in routes) if self.apart else 0
        return FLEET_PENALTY * (max(0, extra) + shared)

    def load(self, route):
        return int(self.demand[route].sum()) if route else 0

    # --- operators -----------------------------------------------------------------
    def repair(self, routes):
        """Capacity repair: an overloaded route sheds its last targets into the route with
        room whose last target is nearest, or into a new route."""
        routes = [r for r in routes if r]
        loads = [self.load(r) for r in routes]
        for a in range(len(routes)):
            while loads[a] > self.capacity:
                u = routes[a].pop()
                loads[a] -= self.demand[u]
                fits = [b for b in range(len(routes)) if b != a and loads[b] + self.demand[u] <= self.capacity]
                if fits:
                    b = min(fits, key=lambda b: self.D[u, routes[b][-1]] if routes[b] else self.D[u, 0])
                    routes[b].append(u)
                    loads[b] += self.demand[u]
                else:
                    routes.append([u])
                    loads.append(int(self.demand[u]))
        if self.max_routes is not None:
            self._fleet_repair(routes, loads)
        return routes

    def _fleet_repair(self, routes, loads):
        """While there are more routes than vehicles, the least loaded route is dissolved, each
        of its targets going where it adds least length in a route with room. When a target
        finds no room, every target is packed afresh, largest demand first, into the
        vehicles (first fit decreasing; each keeps the targets in their old order); if even
        that fails they stay in one extra route, which fleet_penalty pays for. In place."""
        D, demand = self.D, self.demand
        while len(routes) > self.max_routes:
            a = min(range(len(routes)), key=lambda k: loads[k])
            dissolved = routes.pop(a)
            loads.pop(a)
            for i, u in enumerate(dissolved):
                best = None
                for b, r in enumerate(routes):
                    if loads[b] + demand[u] > self.capacity:
                        continue
                    for pos in range(len(r) + 1):
                        before, after = (r[pos - 1] if pos else 0), (r[pos] if pos < len(r) else 0)
                        added = D[before, u] + D[u, after] - D[before, after]
                        if best is None or added < best[0]:
                            best = (added, b, pos)
                if best is None:
                    routes.append(dissolved[i:])
                    loads.append(int(demand[dissolved[i:]].sum()))
                    packed = self._first_fit_decreasing(routes)
                    if packed is not None:
                        routes[:] = packed
                    return
                _, b, pos = best
                routes[b].insert(pos, u)
                loads[b] += int(demand[u])

    def _first_fit_decreasing(self, routes):
        """The routes' targets packed into max_routes vehicles, or None if they do not fit."""
        order = [u for r in routes for u in r]
        rank = {u: i for i, u in enumerate(order)}
        bins, room = [[] for _ in range(self.max_routes)], [self.capacity] * self.max_routes
        for u in sorted(order, key=lambda u: (-self.demand[u], rank[u])):
            b = next((b for b in range(self.max_routes) if room[b] >= self.demand[u]), None)
            if b is None:
                return None
            bins[b].append(u)
            room[b] -= int(self.demand[u])
        return [sorted(b, key=rank.get) for b in bins if b]

    def crossover(self, a, b):
        """GVR insertion crossover: a sub-route of b goes into a copy of a, right after the
        target of a nearest to the sub-route's first target; its targets leave their old places."""
        donor = b.routes[self.rng.integers(len(b.routes))]
        i = self.rng.integers(len(donor))
        j = self.rng.integers(i, len(donor))
        piece = donor[i:j + 1]
        moved = set(piece)
        child = [[c for c in r if c not in moved] for r in a.routes]
        child = [r for r in child if r]
        best, where = np.inf, None
        for ri, r in enumerate(child):
            for pi, c in enumerate(r):
                d = self.D[c, piece[0]]
                if d < best:
                    best, where = d, (ri, pi)
        if where is None or self.D[0, piece[0]] < best:
            child.append(list(piece))
        else:
            ri, pi = where
            child[ri][pi + 1:pi + 1] = piece
        return child

    def mutate(self, routes):
        rng, s = self.rng, self.s
        routes = [list(r) for r in routes if r]
        if rng.random() < s.p_swap:                       # two targets exchange places
            a, b = rng.integers(len(routes), size=2)
            i, j = rng.integers(len(routes[a])), rng.integers(len(routes[b]))
            routes[a][i], routes[b][j] = routes[b][j], routes[a][i]
        if rng.random() < s.p_inversion:                  # a stretch of one route reversed
            r = routes[rng.integers(len(routes))]
            if len(r) > 1:
                i, j = sorted(rng.integers(len(r), size=2))
                r[i:j + 1] = r[i:j + 1][::-1]
        if rng.random() < s.p_displacement:               # a stretch moves elsewhere (maybe a new route)
            a = rng.integers(len(routes))
            i, j = sorted(rng.integers(len(routes[a]), size=2))
            piece = routes[a][i:j + 1]
            del routes[a][i:j + 1]
            b = rng.integers(len(routes) + 1)
            if b == len(routes):
                routes.append(piece)
            else:
                k = rng.integers(len(routes[b]) + 1)
                routes[b][k:k] = piece
        if rng.random() < s.p_insertion:                  # one target moves elsewhere
            a = rng.integers(len(routes))
            if routes[a]:
                u = routes[a].pop(rng.integers(len(routes[a])))
                b = rng.integers(len(routes))
                routes[b].insert(rng.integers(len(routes[b]) + 1), u)
        return [r for r in routes if r]

    def local_search(self, routes):
        """Relocate / swap / 2-opt / 2-opt* to a local optimum (numba)."""
        R = np.zeros((len(routes) + 1, self.n + 1), np.int64)
        lens = np.zeros(len(routes) + 1, np.int64)
        load = np.zeros(len(routes) + 1, np.int64)
        for a, r in enumerate(routes):
            R[a, :len(r)] = r
            lens[a] = len(r)
            load[a] = self.load(r)
        improve(R, lens, load, self.D, self.demand, self.capacity, self.nb, self.s.ls_rounds)
        return [[int(c) for c in R[a, :lens[a]]] for a in range(len(lens)) if lens[a] > 0]

    def make(self, routes):
        routes = self.local_search(self.repair(routes))
        return Solution(routes, self.cost(routes))

    def random_solution(self):
        """A random giant tour cut into routes as it fills the vehicles (split by capacity)."""
        tour = list(self.rng.permutation(np.arange(1, self.n + 1)))
        routes, current, load = [], [], 0
        for c in tour:
            if load + self.demand[c] > self.capacity:
                routes.append(current)
                current, load = [], 0
            current.append(int(c))
            load += self.demand[c]
        routes.append(current)
        return routes

    # --- the GA --------------------------------------------------------------------
    def run(self, time_limit=None, generations=None, progress=None):
        if time_limit is None and generations is None:
            raise ValueError("give a time limit or a number of generations")
        t0 = time.perf_counter()
        pop = [self.make(self.random_solution()) for _ in range(self.s.population)]
        pop.sort(key=lambda x: x.cost)
        history = [(0, pop[0].cost)]
        g = 0
        while True:
            if generations is not None and g >= generations:
                break
            if time_limit is not None and time.perf_counter() - t0 >= time_limit:
                break
            g += 1
            # binary tournaments on cost
            i, j, k, m = self.rng.integers(len(pop), size=4)
            a = pop[min(i, j)]
            b = pop[min(k, m)]
            child = self.make(self.mutate(self.crossover(a, b)))
            if all(abs(child.cost - p.cost) > 1e-9 for p in pop) and child.cost < pop[-1].cost:
                pop[-1] = child
                pop.sort(key=lambda x: x.cost)
            if g % 200 == 0:
                history.append((g, pop[0].cost))
                if progress:
                    progress(g, pop[0].cost)
        history.append((g, pop[0].cost))
        return RouterResult(pop[0].copy(), g, time.perf_counter() - t0, history)


def feasible(routes, demand, capacity, n, max_routes=None):
    """Every target exactly once, no route over capacity, and at most max_routes routes."""
    seen = sorted(c for r in routes for c in r)
    fleet = max_routes is None or len([r for r in routes if r]) <= max_routes
    return fleet and seen == list(range(1, n + 1)) and all(sum(demand[c] for c in r) <= capacity for r in routes)
