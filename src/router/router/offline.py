"""The router's job without ROS: a mission routed with its triplets planned in this process
by the planner core, by the node's own rules (goal seeds, the fleet, unplannable triplets,
joints, plan assembly). For benchmarks and tests that need the plan of a mission without
starting the graph."""
from path_planner.planner import plan_triplet
from path_planner.problem import PlanningError

from .cvrplib import rounded_distances
from .gvr import Gvr, GvrSettings
from .joints import JointRule
from .oracle_ga import evolve_with_triplets
from .plan import assemble_plan, goal_seed, joints_check, unplannable_entry
from .swath import store_triplet, triplet_vehicle
from .triplets import TripletCache


def triplet_buyer(surface, points, weights, vehicle, planner_settings, router_seed, cache, formation=None):
    """The GA's `buy(keys)` with the planner core in this process: each triplet planned with
    the node's goal seed, stored as the node stores it (an unplannable one as the node does;
    with `formation`, a swath.FormationVehicle, costed as that formation flies it)."""
    def buy(keys):
        for key in keys:
            a, b, c = (tuple(points[i]) for i in key)
            try:
                r = plan_triplet(surface, a, b, c, weights, vehicle, planner_settings, seed=goal_seed(router_seed, key))
            except PlanningError:
                cache.put(key, *unplannable_entry(points, key))
                continue
            waypoints = [(w[0], w[1], 0.0) for w in r.chosen.waypoints]
            costs = (r.full_cost, r.half_cost, r.cost, r.risk, r.half_risk)
            store_triplet(cache, key, waypoints, r.chosen.mid_index, costs, [(p.cost, p.risk) for p in r.pareto],
                          formation, surface, weights)
    return buy


def route_mission(mission, surface, grid, planner_settings, vehicle, formation=None):
    """(Plan, TripletCache) of `mission` (router.mission.Mission) on `surface` (the planner's
    layers) and `grid` (terrain_server.grid.Grid), with the mission's router settings; its
    triplets costed as the mission's largest sub-swarm flies them in `formation` (the
    uav_agent Formation) unless the mission says `router.triplets: single_vehicle`."""
    points = mission.points
    settings = mission.router
    seed = settings.seed
    cache = TripletCache("", {})
    flies = triplet_vehicle(mission, formation)
    buy = triplet_buyer(surface, points, mission.weights, vehicle, planner_settings, seed, cache, flies)
    gvr = Gvr(rounded_distances(points), mission.demand, mission.capacity,
              GvrSettings(population=settings.population), seed=seed, **mission.fleet)
    rule = JointRule(grid, vehicle.turn_limit, vehicle.min_leg)
    best, _ = evolve_with_triplets(gvr, cache, buy, settings.generations, points=points,
                                   turn_moves=settings.turn_moves,
                                   joints_ok=joints_check(cache, points, rule))
    plan = assemble_plan(best.routes, cache, points, mission.subswarm_uavs, rule, mission.tot_targets)
    return plan, cache


def swarm_routes(plan, depot):
    """(routes, sizes, fly_over) for uav_agent.swarm.build_swarm from a Plan, as the agents
    take them from the MissionPlan (uav_agent.ros_io.routes_from_plan): each route from and
    back to the depot itself, flown over at its targets."""
    routes, fly_over = [], []
    for r in plan.routes:
        routes.append([tuple(depot)] + [tuple(p[:2]) for p in r.waypoints] + [tuple(depot)])
        fly_over.append([False] + [k in r.target_at for k in range(len(r.waypoints))] + [False])
    return routes, [r.num_uavs for r in plan.routes], fly_over
