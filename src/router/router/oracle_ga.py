"""The GVR run with triplet costs (thesis 3.3.3, figure 3.17): each generation's children
are made and improved on the Euclidean proxy, then every triplet they need that the cache
lacks is bought at once (one call of `buy`, which the node answers through the planner
pool), and the children are ranked by their true triplet cost."""
import time

from .gvr import Solution
from .triplets import missing, routes_cost


def evolve_with_triplets(gvr, cache, buy, generations, progress=None):
    """`buy(keys)` solves the triplet keys and puts them into `cache`. Returns the best
    Solution (true triplet cost) and the history [(generation, best cost)]."""
    t0 = time.perf_counter()

    def fitness(routes):
        """The true triplet cost, plus the GA's penalty for a fleet the repair could not meet."""
        return routes_cost(routes, cache) + gvr.fleet_penalty(routes)

    pop = [gvr.make(gvr.random_solution()) for _ in range(gvr.s.population)]
    buy(missing([p.routes for p in pop], cache))
    for p in pop:
        p.cost = fitness(p.routes)
    pop.sort(key=lambda s: s.cost)
    history = [(0, pop[0].cost)]
    for g in range(1, generations + 1):
        children = []
        for _ in range(gvr.s.population):
            i, j, k, m = gvr.rng.integers(len(pop), size=4)
            child = gvr.make(gvr.mutate(gvr.crossover(pop[min(i, j)], pop[min(k, m)])))
            children.append(child)
        need = missing([c.routes for c in children], cache)
        buy(need)
        for c in children:
            c.cost = fitness(c.routes)
        merged = {tuple(tuple(r) for r in sorted(s.routes)): s for s in pop + children}
        pop = sorted(merged.values(), key=lambda s: s.cost)[:gvr.s.population]
        history.append((g, pop[0].cost))
        if progress:
            progress(g, pop[0].cost, len(need), cache.hit_rate, time.perf_counter() - t0)
    return Solution([list(r) for r in pop[0].routes], pop[0].cost), history
