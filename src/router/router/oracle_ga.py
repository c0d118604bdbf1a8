"""The GVR run with triplet costs (thesis 3.3.3, figure 3.17): each generation's children
are made and improved on the Euclidean proxy, then every triplet they need that the cache
lacks is bought at once (one call of `buy`, which the node answers through the planner
pool), and the children are ranked by their true triplet cost. With `turn_moves` > 0 the
children are then improved by the local search that sees turns (turn_search.py): the
missing triplets of each child's `turn_moves` best-estimated moves are bought in the same
purchase, and moves priced from bought triplets are applied while they improve."""
import time

from .gvr import FLEET_PENALTY, Solution
from .plan import UNPLANNABLE
from .triplets import missing, routes_cost
from .turn_search import TripletCosts, TurnEstimate, descend, proposals

TURN_SEARCH_ROUNDS = 10        # moves applied per child at most


def evolve_with_triplets(gvr, cache, buy, generations, progress=None, points=None, turn_moves=0,
                         joints_ok=None):
    """`buy(keys)` solves the triplet keys and puts them into `cache`; `points` (node id ->
    (x, y)) are needed with turn_moves > 0; `joints_ok(route)` (plan.joints_check), if given,
    says whether a route's joints can be flown: a route that cannot costs FLEET_PENALTY, so
    the plan assembles. Returns the best Solution (true triplet cost) and the history
    [(generation, best cost)]."""
    if turn_moves > 0 and points is None:
        raise ValueError("turn_moves needs the mission's points")
    t0 = time.perf_counter()
    estimate = TurnEstimate(points) if turn_moves > 0 else None

    def fitness(routes):
        """The true triplet cost, plus the GA's penalties for a fleet the repair could not meet
        and for routes whose joints cannot be flown."""
        unflyable = sum(not joints_ok(r) for r in routes) if joints_ok is not None else 0
        return routes_cost(routes, cache) + gvr.fleet_penalty(routes) + FLEET_PENALTY * unflyable

    def buy_and_rank(solutions):
        """One purchase for the solutions' triplets (and their best turn moves'), then the
        turn search and the true cost of each. Returns how many triplets were bought."""
        need = missing([s.routes for s in solutions], cache)
        if estimate is not None:
            estimate.fit(cache, UNPLANNABLE)
            costs = TripletCosts(cache, estimate)
            extra = []
            for s in solutions:
                extra += proposals(s.routes, costs, gvr.nb, gvr.demand, gvr.capacity, gvr.fleet_penalty,
                                   turn_moves)
            asked = set(need)
            extra = [k for k in dict.fromkeys(extra) if k not in cache and k not in asked]
            cache.lookups += len(extra)         # looked up, not there: bought
            need += extra
        buy(need)
        if estimate is not None:
            costs = TripletCosts(cache, estimate)
            for s in solutions:
                s.routes, _ = descend(s.routes, costs, gvr.nb, gvr.demand, gvr.capacity, gvr.fleet_penalty,
                                      TURN_SEARCH_ROUNDS)
        for s in solutions:
            s.cost = fitness(s.routes)
        return len(need)

    pop = [gvr.make(gvr.random_solution()) for _ in range(gvr.s.population)]
    buy_and_rank(pop)
    pop.sort(key=lambda s: s.cost)
    history = [(0, pop[0].cost)]
    for g in range(1, generations + 1):
        children = []
        for _ in range(gvr.s.population):
            i, j, k, m = gvr.rng.integers(len(pop), size=4)
            child = gvr.make(gvr.mutate(gvr.crossover(pop[min(i, j)], pop[min(k, m)])))
            children.append(child)
        bought = buy_and_rank(children)
        merged = {tuple(tuple(r) for r in sorted(s.routes)): s for s in pop + children}
        pop = sorted(merged.values(), key=lambda s: s.cost)[:gvr.s.population]
        history.append((g, pop[0].cost))
        if progress:
            progress(g, pop[0].cost, bought, cache.hit_rate, time.perf_counter() - t0)
    return Solution([list(r) for r in pop[0].routes], pop[0].cost), history
