"""From what the swarm knows in flight to a plan revision (no ROS): the sub-swarms still
flying as vehicles (retask.Vehicle), the open targets assigned (retask.assign), each chosen
route planned as triplets (the planner core in this process, or the pool through the same
interface), trimmed to the endurance its flown reference shows, and the routes that changed
as a uav_agent.revision.Revision.

A route re-planned in flight starts at a pose, where its sub-swarm's reference is at the
revision's tick and the heading it has there. Its first triplet is (back, start, first
target) with `back` BACK_CELLS cells behind the start along that heading, and only its part
from the start on is flown: the planner's turn limit then holds across the switch, as at
every other waypoint. Every later triplet is charged and flown from its mid (4.2.5).

When threats shoot, a planned route is trimmed for risk (trim_for_risk): its expected value
weighs each target by the odds that the sub-swarm still flies when it gets there, and a
target whose detour costs the targets after it more than it brings is dropped.
"""
import math
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from path_planner.planner import plan_triplet
from path_planner.problem import PlanningError
from uav_agent import model as m
from uav_agent.reference import sub_swarm_reference
from uav_agent.revision import Revision, RouteRevision
from uav_agent.swarm import subswarm_body

from .plan import goal_seed
from .retask import DROP_ENDURANCE, DROP_NO_FLEET, DROP_RISK, DROP_UNREACHABLE, INF, Vehicle, assign, node_matrix

BACK_CELLS = (1.5, 3.0, 6.0)   # a pose's back point lies this many cells behind it (more when the turn needs room)
ROUTE_STRETCH = 1.25      # estimate: a planned route flies this much more than its straight legs
COORD_DECIMALS = 1        # triplets are cached by their points rounded to 0.1 m
EXPOSURE_WEIGHT = 3.0     # a metre of straight leg over a known kill zone counts as this many more


@dataclass
class Fleet:
    """One sub-swarm as the re-planner sees it."""
    subswarm: int
    start: tuple              # (x, y, heading rad): its reference's pose at the tick (heading NaN: the depot)
    capacity: int             # demand it can still serve
    endurance_s: float        # flight time left, s (inf: no limit)
    cruise: float             # airspeed of its reference, m/s
    must_return: bool = True
    uavs: int = 1             # UAVs still flying in it (the odds one of them reaches a target under attrition)


def triplet_key(a, b, c):
    """A triplet's cache key: its points rounded to COORD_DECIMALS."""
    return tuple(round(float(v), COORD_DECIMALS) for p in (a, b, c) for v in p[:2])


def triplet_seed(router_seed, key):
    """The planner seed of a triplet given by its points (plan.goal_seed of its rounded metres)."""
    return goal_seed(router_seed, tuple(int(abs(v)) % 10007 for v in key[::2]))


class TripletPaths:
    """Planned triplet paths by their points, cached. solve({key: (a, b, c, seed)}) returns
    {key: (waypoints [(x, y)], mid index) or PlanningError}: the planner core in this process
    (`in_process`), or the planner pool (the router node). Points of which two in a row share
    a cell (a pose right over its next target) are straight legs, not a planner's problem."""

    def __init__(self, solve, cell_of, seed=1):
        self.solve, self.cell_of, self.seed = solve, cell_of, seed
        self.cache = {}
        self.solved = 0

    def paths(self, triplets):
        """For each (a, b, c) of points: (waypoints [(x, y)], mid index) or the PlanningError."""
        keys = [triplet_key(*t) for t in triplets]
        jobs = {}
        for key, (a, b, c) in zip(keys, triplets):
            if key in self.cache or key in jobs:
                continue
            try:
                cells = [self.cell_of(float(p[0]), float(p[1])) for p in (a, b, c)]
            except PlanningError as exc:
                self.cache[key] = exc
                continue
            if cells[0] == cells[1] or cells[1] == cells[2]:
                self.cache[key] = ([tuple(map(float, p[:2])) for p in (a, b, c)], 1)
                continue
            jobs[key] = (a[:2], b[:2], c[:2], triplet_seed(self.seed, key))
        if jobs:
            self.cache.update(self.solve(jobs))
            self.solved += len(jobs)
        return [self.cache[key] for key in keys]

    @classmethod
    def in_process(cls, surface, weights, vehicle, settings, seed=1):
        """Solved by the planner core in this process, as a planner of the pool solves them."""
        def solve(jobs):
            out = {}
            for key, (a, b, c, goal_seed_) in jobs.items():
                try:
                    r = plan_triplet(surface, a, b, c, weights, vehicle, settings, seed=goal_seed_)
                    out[key] = ([tuple(map(float, w[:2])) for w in r.chosen.waypoints], r.chosen.mid_index)
                except PlanningError as exc:
                    out[key] = exc
            return out
        return cls(solve, surface.cell_of, seed)


def route_nodes(fleet: Fleet, targets_xy, order, depot, cell_size):
    """(points of the route's triplets, whether its first triplet is flown from its mid):
    from a pose, [back, start, targets..., depot]; from the depot, [depot, targets..., depot]."""
    stops = [tuple(map(float, targets_xy[t])) for t in order]
    x, y, heading = fleet.start
    if not math.isfinite(heading):
        return [tuple(depot)] + stops + [tuple(depot)], False
    back = (x - BACK_CELLS[0] * cell_size * math.cos(heading), y - BACK_CELLS[0] * cell_size * math.sin(heading))
    return [back, (x, y)] + stops + [tuple(depot)], True


def plan_route(fleet, targets_xy, order, depot, paths, cell_size):
    """(waypoints (k, 2), fly_over (k,), None), or (None, None, target) naming the target
    whose triplet no planner could plan. Each part of the route ends at its node, a target's
    waypoint moved onto the target itself (flown over)."""
    nodes, from_mid = route_nodes(fleet, targets_xy, order, depot, cell_size)
    k = len(order)
    count = k + 1 if from_mid else max(k, 1)
    triplets = [tuple(nodes[i:i + 3]) for i in range(count)]
    solved = paths(triplets)
    for i in range(0 if from_mid else 1, len(triplets)):
        solved[i] = _with_room(triplets[i], solved[i], paths, cell_size)
    points, over = [], []
    for i, (_triplet, result) in enumerate(zip(triplets, solved)):
        if isinstance(result, PlanningError):
            return None, None, order[min(i, k - 1) if from_mid else min(i + 1, k - 1)]
        waypoints, mid = result
        whole = i == 0 and not from_mid
        piece = [tuple(map(float, w[:2])) for w in waypoints[0 if whole else (mid if i == 0 else mid + 1):]]
        if i == 0 and from_mid:
            piece[0] = tuple(map(float, nodes[1]))    # exactly the pose, not its cell's centre
        if whole and k >= 1:                          # from the depot: the first target is its mid
            piece[mid] = tuple(map(float, targets_xy[order[0]]))
        if whole:
            piece[0] = tuple(map(float, depot))
        ends = i if from_mid else i + 1
        over += [whole and j == mid and k >= 1 for j in range(len(piece))]
        points += piece
        if ends < k and not (whole and k == 1):       # this part ends at target `ends`
            points[-1] = tuple(map(float, targets_xy[order[ends]]))
            over[-1] = True
    points[-1] = tuple(map(float, depot))
    over[-1] = False
    return np.array(points, dtype=float), np.array(over, dtype=bool), None


def _with_room(triplet, first, paths, cell_size):
    """A triplet flown from its mid only needs its start for the direction it comes in from:
    while the planner cannot turn at the mid (a start too near it, as a pose right before its
    next target), the start is moved back along that direction (BACK_CELLS); at last the
    straight leg from the mid (the reference still turns within the formation's limits)."""
    a, b, c = triplet
    for back_cells in BACK_CELLS:
        if not isinstance(first, PlanningError):
            return first
        d = max(math.hypot(a[0] - b[0], a[1] - b[1]), 1e-9)
        back = (b[0] + (a[0] - b[0]) * back_cells * cell_size / d, b[1] + (a[1] - b[1]) * back_cells * cell_size / d)
        first = paths([(back, b, c)])[0]
    if isinstance(first, PlanningError):
        return [b[:2], c[:2]], 0
    return first


@dataclass
class Replanned:
    routes: dict = field(default_factory=dict)     # sub-swarm -> target ids in flying order
    flown: dict = field(default_factory=dict)      # sub-swarm -> (waypoints, fly_over) planned
    dropped: dict = field(default_factory=dict)    # target id -> reason
    value: float = 0.0


def replan(fleet, open_targets, targets_xy, demand, value, depot, paths, setup, cell_size, turn_radius,
           exposure=None, search=(), survival=None):
    """Assign the open targets (ids) to the fleet (list of Fleet), plan each route, and trim
    every route whose flown reference outlasts its endurance (its least valuable target
    dropped, then planned again). setup: the uav_agent SwarmSetup flown (formation, layout);
    exposure(points) -> (k, k) metres of each straight leg in a known kill zone, weighed
    EXPOSURE_WEIGHT times in the assignment's estimate; search: ids of search nodes (demand
    0), inserted into the routes only after the targets are assigned (search_insertions) and
    reached by no straight leg over a known kill zone (a search must not cost UAVs): which
    sub-swarm serves which target, in which order, is the same with or without them.
    survival(xy (T, 2)) -> (T,): a UAV's odds of surviving the known threats' attrition along
    a reference flown tick by tick (Monitor.survival_along), None when threats do not shoot:
    then each route is trimmed for risk too (trim_for_risk)."""
    open_targets = list(open_targets)
    out = Replanned()
    if not fleet:
        out.dropped = {t: DROP_NO_FLEET for t in open_targets}
        return out
    length = node_matrix(depot, [f.start for f in fleet], targets_xy[open_targets], turn_radius)
    searching = np.array([t in search for t in open_targets], dtype=bool)
    if exposure is not None:
        nodes = np.vstack([np.asarray(depot, float).reshape(1, 2), [f.start[:2] for f in fleet],
                           np.asarray(targets_xy, float)[open_targets].reshape(-1, 2)])
        exposed = exposure(nodes)
        length = length + EXPOSURE_WEIGHT * exposed
        unsafe = np.concatenate([np.zeros(1 + len(fleet), dtype=bool), searching])[:, None] & (exposed > 0)
        length[unsafe | unsafe.T] = INF
    vehicles = [Vehicle(f.subswarm, f.capacity, f.endurance_s * f.cruise / ROUTE_STRETCH, f.must_return) for f in fleet]
    first = 1 + len(fleet)
    goals, areas = np.flatnonzero(~searching), np.flatnonzero(searching)     # positions in open_targets
    keep = np.concatenate([np.arange(first), first + goals])
    ids = np.asarray(open_targets, dtype=np.int64)
    chosen = assign(length[np.ix_(keep, keep)], vehicles, demand[ids[goals]], value[ids[goals]])
    out.dropped = {open_targets[goals[t]]: why for t, why in chosen.dropped.items()}
    routes = {s: [int(goals[t]) for t in r] for s, r in chosen.routes.items()}
    if len(areas):
        routes = search_insertions(length, vehicles, routes, areas, first)
    for f in fleet:
        order = [open_targets[t] for t in routes.get(f.subswarm, [])]
        at_depot = not math.isfinite(f.start[2])
        while order or not at_depot:                 # at the depot with nothing to serve: stays on the ground
            xy, over, unreachable = plan_route(f, targets_xy, order, depot, paths, cell_size)
            if unreachable is not None:
                out.dropped[unreachable] = DROP_UNREACHABLE
                order.remove(unreachable)
                continue
            if not order or not math.isfinite(f.endurance_s) or flight_s(setup, f, xy, over) <= f.endurance_s:
                if survival is not None and order:
                    plan = partial(plan_route, f, targets_xy, depot=depot, paths=paths, cell_size=cell_size)
                    order, xy, over, risky = trim_for_risk(setup, f, order, xy, over, value, survival, plan)
                    out.dropped.update({t: DROP_RISK for t in risky})
                out.routes[f.subswarm] = order
                out.flown[f.subswarm] = (xy, over)
                break
            least = min(order, key=lambda t: (value[t], -order.index(t)))
            out.dropped[least] = DROP_ENDURANCE
            order.remove(least)
    out.value = float(sum(value[t] for r in out.routes.values() for t in r))
    return out


def expected_value(setup, fleet: Fleet, xy, over, order, value, survival) -> float:
    """The value the route's targets (`order`, flown over at the `over` waypoints in that
    order) bring in expectation: each one's value times the odds that at least one of the
    sub-swarm's fleet.uavs UAVs is still flying when its reference passes it."""
    table, end, _, _ = route_reference(setup, fleet, xy, over)
    table = table[: max(end, 1)]
    alive = 1.0 - (1.0 - survival(table[:, [m.R_X, m.R_Y]])) ** fleet.uavs
    waypoint = table[:, m.R_WAYPOINT]
    total = 0.0
    for t, w in zip(order, np.flatnonzero(over)):
        passed = np.flatnonzero(waypoint > w)
        total += float(value[t]) * float(alive[passed[0] if len(passed) else -1])
    return total


def trim_for_risk(setup, fleet: Fleet, order, xy, over, value, survival, plan):
    """(order, xy, over, dropped): the route with the targets dropped whose risk costs more
    than they bring, greedily: while leaving out one target raises the route's expected
    value (a detour deep into a kill zone that the sub-swarm may not come out of, taking the
    targets after it along), the one that raises it most is left out and the route planned
    again (plan(order) -> plan_route's answer). A route that brings its whole value is kept
    as it is: no target's odds are below 1, and a route with fewer targets brings less."""
    dropped = []
    best = expected_value(setup, fleet, xy, over, order, value, survival)
    if best >= float(sum(value[t] for t in order)) - 1e-9:
        return order, xy, over, dropped
    while len(order) > 1:            # leaving out the only target brings 0, never more
        trials = []
        for t in order:
            rest = [u for u in order if u != t]
            rest_xy, rest_over, unreachable = plan(rest)
            if unreachable is None:
                trials.append((expected_value(setup, fleet, rest_xy, rest_over, rest, value, survival), t,
                               rest, rest_xy, rest_over))
        if not trials:
            break
        gain, t, rest, rest_xy, rest_over = max(trials, key=lambda trial: trial[0])
        if gain <= best + 1e-9:
            break
        best, order, xy, over = gain, rest, rest_xy, rest_over
        dropped.append(t)
    return order, xy, over, dropped


def search_insertions(length, vehicles, routes, areas, first):
    """The routes (vehicle -> node positions, rows of `length` less `first`) with the search
    nodes `areas` inserted, greedily, each where it adds the fewest estimated metres to a
    route whose estimate stays within its vehicle's endurance; the targets keep their routes
    and their order. Areas no route can take (every leg to them INF: unsafe) are left out."""
    out = {v.subswarm: list(routes.get(v.subswarm, [])) for v in vehicles}
    left = list(areas)

    def path(i, v):
        return [1 + i] + [first + t for t in out[v.subswarm]] + ([0] if v.must_return else [])

    def cost(nodes):
        return float(sum(length[a, b] for a, b in zip(nodes, nodes[1:])))
    while left:
        best = None
        for i, v in enumerate(vehicles):
            nodes = path(i, v)
            base = cost(nodes)
            for a in left:
                for k in range(1, len(nodes) + (0 if v.must_return else 1)):
                    trial = nodes[:k] + [first + a] + nodes[k:]
                    c = cost(trial)
                    if c <= v.endurance_m and c < INF / 2 and (best is None or c - base < best[0]):
                        best = (c - base, v.subswarm, k - 1, a)
        if best is None:
            break
        _, s, k, a = best
        out[s].insert(k, int(a))
        left.remove(a)
    return {s: r for s, r in out.items() if r}


def route_reference(setup, fleet: Fleet, xy, over):
    """(table, end tick, fore, lane): the sub-swarm's reference flying this route home (its end
    tick), or until it passes its last target when it need not return; its designed slots."""
    f = setup.formation
    heading = fleet.start[2] if math.isfinite(fleet.start[2]) else None
    xy, over = np.asarray(xy, dtype=float), np.asarray(over, dtype=bool)
    table, end, fore, lane = sub_swarm_reference(f, xy, over, subswarm_body(setup.layout, fleet.subswarm),
                                                 fleet.cruise, heading)
    if not fleet.must_return and over.any():
        passed = np.flatnonzero(table[:, m.R_WAYPOINT] > np.flatnonzero(over)[-1])
        end = int(passed[0]) if len(passed) else len(table)
    return table, end, fore, lane


def flight_s(setup, fleet: Fleet, xy, over) -> float:
    """Seconds the sub-swarm's reference takes to fly this route (route_reference's end)."""
    return route_reference(setup, fleet, xy, over)[1] * setup.formation.simTimeInterval


def revision_of(number, tick, cause, replanned: Replanned, changed, gone=()):
    """The Revision of the re-planned routes of the sub-swarms in `changed`."""
    routes = tuple(RouteRevision(s, *replanned.flown[s]) for s in sorted(changed))
    return Revision(number, tick, routes, cause, tuple(sorted(gone)))
