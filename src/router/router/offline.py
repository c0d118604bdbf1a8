"""The router's job without ROS: a mission routed with its triplets planned in this process
by the planner core, by the node's own rules (goal seeds, the fleet, unplannable triplets,
joints, plan assembly). For benchmarks and tests that need the plan of a mission without
starting the graph."""
from path_planner.planner import plan_triplet
from path_planner.problem import PlanningError, Weights

from .cvrplib import rounded_distances
from .gvr import Gvr, GvrSettings
from .joints import JointRule
from .oracle_ga import evolve_with_triplets
from .plan import assemble_plan, goal_seed, unplannable_entry
from .triplets import TripletCache


def route_mission(mission, surface, grid, planner_settings, vehicle):
    """(Plan, TripletCache) of `mission` (router.mission.Mission) on `surface` (the planner's
    layers) and `grid` (terrain_server.grid.Grid), with the mission's router settings."""
    points = mission.points
    weights = Weights(**mission.weights)
    seed = int(mission.router.get("seed", 1))
    cache = TripletCache("", {})

    def buy(keys):
        for key in keys:
            a, b, c = (tuple(points[i]) for i in key)
            try:
                r = plan_triplet(surface, a, b, c, weights, vehicle, planner_settings, seed=goal_seed(seed, key))
            except PlanningError:
                cache.put(key, *unplannable_entry(points, key))
                continue
            cache.put(key, r.full_cost, r.half_cost, [(w[0], w[1], 0.0) for w in r.chosen.waypoints],
                      r.chosen.mid_index, r.cost, r.risk, r.half_risk,
                      [(p.cost, p.risk) for p in r.pareto])

    gvr = Gvr(rounded_distances(points), mission.demand, mission.capacity,
              GvrSettings(population=int(mission.router.get("population", 12))), seed=seed,
              max_routes=len(mission.subswarm_uavs), apart=[t + 1 for t in mission.tot_targets])
    best, _ = evolve_with_triplets(gvr, cache, buy, int(mission.router.get("generations", 15)))
    plan = assemble_plan(best.routes, cache, points, mission.subswarm_uavs,
                         JointRule(grid, vehicle.turn_limit, vehicle.min_leg), mission.tot_targets)
    return plan, cache
