"""The router's rules beyond the GA, without ROS: the seed of each triplet goal, the prefetch
choice for an idle planner (figure 3.17), what the cache holds for a triplet no planner could
plan, and the plan's assembly from the best individual (the node only turns it into a
MissionPlan message)."""
from dataclasses import dataclass, field

import numpy as np

from .joints import JointError, repair_joints, route_joints
from .mission import MissionError
from .triplets import route_triplets, route_waypoints, routes_cost, routes_risk

UNPLANNABLE = 1e12   # cost of a triplet every planner refused (a plan through it is an error)
SEED_RULE = "goal_seed/1"   # names goal_seed's formula in the triplet cache key
CACHE_FORMAT = 2            # bump when TripletCache entries gain or change a field


def goal_seed(router_seed: int, key) -> int:
    """The planner seed of triplet `key` (node ids): the same triplet always gets the same
    seed in one mission, whichever planner solves it and whenever."""
    return int(router_seed * 1000003 + key[0] * 10007 + key[1] * 101 + key[2])


def prefetch_key(nearest, rng, taken, tries=50):
    """A triplet likely needed soon: a target, one of its nearest targets and one of that
    one's nearest (or the depot), three different nodes with a target in the middle, not
    `taken(key)` (cached or asked for); None after `tries` draws. nearest: (nodes, k) ids."""
    for _ in range(tries):
        a = int(rng.integers(0, len(nearest)))
        b = int(nearest[a][rng.integers(0, nearest.shape[1])])
        c = int(nearest[b][rng.integers(0, nearest.shape[1])])
        key = (a, b, c)
        if len({a, b, c}) == 3 and b != 0 and not taken(key):
            return key
    return None


def pool_identity(planners) -> tuple:
    """(terrain hash, settings hash) shared by every planner of the pool (name -> object with
    `.identity`); a MissionError naming them when they disagree: their triplet costs would
    not be comparable, nor the cache keyed by them."""
    seen = {}
    for name, planner in sorted(planners.items()):
        seen.setdefault(planner.identity, []).append(name)
    if len(seen) > 1:
        groups = "; ".join(f"{', '.join(names)}: terrain {t[:12]}, settings {h}" for (t, h), names in seen.items())
        raise MissionError(f"the planners disagree on terrain or settings ({groups}); "
                           "start every planner with the same terrain server and config/planner.yaml")
    return next(iter(seen)) if seen else ("", "")


def cache_key_material(identity, weights, points, router_seed, formation=None) -> dict:
    """Everything that decides a triplet's cost in this mission: the terrain layers and planner
    settings (the pool's identity), the weights, the node coordinates, the seed rule and the
    formation the triplets are costed for (swath.FormationVehicle.describe(); None: one vehicle)."""
    terrain_hash, settings_hash = identity
    return dict(terrain=terrain_hash, planner_settings=settings_hash, weights=weights,
                points=[list(map(float, p)) for p in points], seed_rule=SEED_RULE, router_seed=int(router_seed),
                format=CACHE_FORMAT, formation=formation)


def unplannable_entry(points, key):
    """TripletCache.put's (full, half, waypoints, mid, cost, risk, half_risk) for a triplet
    every planner refused: cost UNPLANNABLE (the GA drops routes through it; a plan that still
    needs it is a mission error), the straight legs, for the record only, never flown."""
    straight = [tuple(float(v) for v in points[i]) + (0.0,) for i in key]
    return UNPLANNABLE, UNPLANNABLE, straight, 1, UNPLANNABLE, 0.0, 0.0


@dataclass
class RoutePlan:
    subswarm_id: int
    num_uavs: int
    target_ids: list            # mission target ids (0-based) in visiting order
    waypoints: list             # (x, y, z) concatenated, each target's waypoint on the target
    target_at: dict             # waypoint index -> target id, by construction
    cost: float                 # first triplet full, later ones half (4.2.5)
    risk: float                 # by the same rule
    length_m: float
    triplet_index: list         # index into Plan.triplets of each triplet used


@dataclass
class Plan:
    routes: list = field(default_factory=list)
    triplets: list = field(default_factory=list)    # cache entries of every triplet used
    keys: list = field(default_factory=list)        # their keys (node ids), same order
    total_cost: float = 0.0
    total_risk: float = 0.0
    joints: int = 0                 # joints between triplet paths checked against the turn limit
    joints_repaired: int = 0        # of them, turning too sharply and repaired


def joints_check(cache, points, joint_rule):
    """route -> whether every joint between its triplet paths can be made flyable
    (joints.repair_joints), memoised per route: what assemble_plan will need, for the GA's
    fitness. A route through an unplannable triplet passes (its cost already rules it out)."""
    memo = {}

    def ok(route):
        key = tuple(route)
        if key not in memo:
            memo[key] = True
            if all(cache.entries[k]["full"] < UNPLANNABLE for k in route_triplets(route)):
                waypoints, where = route_waypoints(route, cache, points)
                try:
                    repair_joints(joint_rule, waypoints, where, route_joints(where))
                except JointError:
                    memo[key] = False
        return memo[key]
    return ok


def assemble_plan(routes, cache, points, subswarm_uavs, joint_rule=None, timed=()) -> Plan:
    """The plan of the GA's routes (lists of node ids): longest route first, sub-swarm i
    flies route i with subswarm_uavs[i] UAVs; with a joints.JointRule, every joint between
    triplet paths is checked against the turn limit and repaired. A MissionError, before
    anything flies, when there are more routes than sub-swarms, a route needs a triplet no
    planner could plan, a joint cannot be repaired, or a route serves two of the `timed`
    targets (time on target times one target per sub-swarm)."""
    plan = Plan()
    routes = sorted(routes, key=len, reverse=True)
    if len(routes) > len(subswarm_uavs):
        raise MissionError(f"the router found {len(routes)} routes but the mission has {len(subswarm_uavs)} "
                           "sub-swarms (subswarm_uavs): raise vehicles.capacity or add sub-swarms")
    timed = set(timed)
    for r in routes:
        both = [int(t - 1) for t in r if int(t - 1) in timed]
        if len(both) > 1:
            raise MissionError(f"time on target: targets {both} ended up on one route (capacity lets a sub-swarm "
                               "serve them all); a sub-swarm can be timed to one target")
    unplanned = [key for r in routes for key in route_triplets(r) if cache.entries[key]["full"] >= UNPLANNABLE]
    if unplanned:
        raise MissionError(f"no planner could plan triplet(s) {', '.join(map(str, unplanned))} (node ids, "
                           "0 = depot) and no route avoids them; see the planners' logs")
    index = {}
    for i, r in enumerate(routes):
        keys = route_triplets(r)
        for key in keys:
            if key not in index:
                index[key] = len(plan.triplets)
                plan.triplets.append(cache.entries[key])
                plan.keys.append(key)
        waypoints, where = route_waypoints(r, cache, points)
        if joint_rule is not None:
            joints = route_joints(where)
            try:
                waypoints, where, repaired = repair_joints(joint_rule, waypoints, where, joints)
            except JointError as exc:
                raise MissionError(f"route {i} (targets {[int(t - 1) for t in r]}): {exc}") from None
            plan.joints += len(joints)
            plan.joints_repaired += repaired
        xy = np.array([p[:2] for p in waypoints], dtype=float)
        plan.routes.append(RoutePlan(
            subswarm_id=i, num_uavs=int(subswarm_uavs[i]) if i < len(subswarm_uavs) else 0,
            target_ids=[int(t - 1) for t in r], waypoints=[tuple(p) for p in waypoints],
            target_at={k: int(t - 1) for t, k in zip(r, where)},
            cost=routes_cost([r], cache),
            risk=routes_risk([r], cache),
            length_m=float(np.hypot(*np.diff(xy, axis=0).T).sum()) if len(xy) > 1 else 0.0,
            triplet_index=[index[k] for k in keys]))
    plan.total_cost = sum(r.cost for r in plan.routes)
    plan.total_risk = sum(r.risk for r in plan.routes)
    return plan
