"""router node: the GVR with triplet costs bought from the planner pool; publishes the
latched MissionPlan on /mission/plan.

It reads a mission (config/missions/*.yaml), finds the planners on /planner_pool/announce,
runs the GA, buying every generation's missing triplets at once (figure 3.18: one goal per
planner, the next to whichever finishes first; goals of a planner that dies or times out
go to another), persists the triplet cache, and latches the plan."""
import time
from dataclasses import asdict, dataclass

import numpy as np
import rclpy
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point
from rclpy.node import Node

from swarm_contracts import names, timeouts
from swarm_contracts.parameters import declare, declare_overrides, setting, table
from swarm_contracts.qos import LATCHED_QOS
from swarm_contracts.status import READY, StatusWriter, node_or_exit, spin_until_shutdown
from swarm_msgs.msg import MeasuresOfMerit, MissionPlan, ParetoPoint, Route, TripletFront, Waypoint
from terrain_server.client import grid_of
from uav_agent.formation import SwarmInputError, load_formation
from uav_agent.ros_io import routes_from_plan
from uav_agent.swarm import build_swarm

from .cvrplib import rounded_distances
from .goals import triplet_goal
from .gvr import Gvr, GvrSettings
from .in_flight_node import InFlightRouter, fetch_layers
from .joints import JointRule
from .mission import MissionError, RouterSettings, check_mission, load_mission
from .oracle_ga import evolve_with_triplets
from .plan import assemble_plan, cache_key_material, goal_seed, joints_check, pool_identity, prefetch_key, unplannable_entry
from .pool import PlannerPool, PoolSettings
from .predicted import predicted
from .swath import store_triplet, triplet_vehicle
from .triplets import TripletCache


@dataclass(frozen=True)
class RouterNodeSettings:
    """The router node's own parameters (the pool's are PoolSettings', the GA's the mission's
    router: section, overridden by router.* parameters)."""
    mission_file: str = setting("config/missions/default.yaml", "mission YAML or GeoJSON")
    triplet_cache_dir: str = setting("cache/triplets", "triplet cache directory; empty disables persistence")
    frame_id: str = setting(names.MAP_FRAME, "frame of the plan")
    terrain_service: str = setting(names.GET_TERRAIN, "GetTerrain service: the planning grid of the plan and its joints")
    terrain_timeout: float = setting(timeouts.TERRAIN_S, "seconds to wait for the terrain server")
    in_flight: bool = setting(False, "re-task in flight: judge the sim clock's checkpoints "
                                     f"({names.CHECKPOINT_REQUEST}) with the mission monitor and publish plan "
                                     f"revisions on {names.REVISIONS}")
    formation_file: str = setting("", "the formation the agents fly (their references): the plan's predicted "
                                      "durations, and in flight the re-planning (empty: the defaults, as "
                                      "config/formation.yaml)")


PARAMETERS = {**table(RouterNodeSettings), **table(PoolSettings)}


class RouterNode(Node):
    def __init__(self):
        super().__init__(names.ROUTER)
        settings = declare(self, RouterNodeSettings)
        pool = declare(self, PoolSettings)
        self.router_overrides = declare_overrides(self, RouterSettings, "router.", "the mission's router")
        self.p = {**asdict(settings), **asdict(pool)}
        check_mission(self.p["mission_file"])      # refused at once; placed on the terrain's grid in load()
        for key, what in pool.problems():
            raise MissionError(f"{key}: {what}, got {self.p[key]}")
        self.plan_pub = self.create_publisher(MissionPlan, names.PLAN, LATCHED_QOS)
        self.pool = PlannerPool(self, goal_timeout=pool.goal_timeout, max_batch=pool.max_batch)

    def load(self):
        """The planning grid from the terrain server, then the mission placed on it (lat/lon
        positions converted, positions off the map refused)."""
        # the layers: a route's predicted figures are measured on them, the flight is judged on them
        self.terrain, self.surface = fetch_layers(self, self.p["terrain_service"], self.p["terrain_timeout"])
        response = self.terrain
        self.grid_msg = g = response.grid
        self.threats, self.clearance = list(response.threats), float(response.clearance)
        self.grid = grid_of(g)
        self.full_mission = load_mission(self.p["mission_file"], self.grid)
        # the take-off plan serves the targets known at take-off; target_ids maps back to the mission's ids
        self.mission, self.target_ids = self.full_mission.take_off()
        try:
            cfg = self.mission.router.overridden(self.router_overrides)
        except ValueError as exc:
            raise MissionError(f"router parameters: {exc}") from None
        self.generations, self.population, self.seed = cfg.generations, cfg.population, cfg.seed
        if cfg.choose != "cost":
            # the choice flies candidate plans (the batch engine): the mission launcher makes it
            # before the graph starts and gives this node the chosen mission
            self.get_logger().warning(f"router.choose: {cfg.choose} is made by the mission launcher; this router "
                                      "plans the mission's own weights (the least-cost plan)")

    def run(self):
        log = self.get_logger()
        self.load()
        if self.p["in_flight"] and self.full_mission.adaptive.allocation == "consensus":
            raise MissionError("in_flight: the mission's adaptive.allocation is consensus: the leads decide in "
                               f"flight (the {names.WORLD} node), not the router")
        m = self.mission
        found = self.pool.wait_for_planners(self.p["min_planners"], self.p["planner_wait"])
        if found < self.p["min_planners"]:
            raise MissionError(f"min_planners: only {found} planner(s) on {names.ANNOUNCE} after "
                               f"{self.p['planner_wait']:.0f} s")
        identity = pool_identity(self.pool.planners)
        self.pool.identity = identity
        terrain_hash = identity[0]
        planner = next(iter(self.pool.planners.values()))      # the joints are checked for the pool's vehicle
        self.joint_rule = JointRule(self.grid, planner.turn_limit, planner.min_leg_m)
        self.vehicle = triplet_vehicle(m, load_formation(self.p["formation_file"],
                                                         {"NumInitUavs": int(sum(m.subswarm_uavs))}))
        self.cache = TripletCache(self.p["triplet_cache_dir"], cache_key_material(
            identity, asdict(m.weights), m.points, self.seed, self.vehicle.describe() if self.vehicle else None))
        costed = (f"as a {len(self.vehicle.body)}-UAV formation flies them (turn radius "
                  f"{self.vehicle.turn_radius_m():.0f} m)" if self.vehicle else "for one vehicle")
        log.info(f"mission '{m.name}': {len(m.targets)} targets, capacity {m.capacity}, {found} planner(s); "
                 f"{len(self.cache.entries)} triplets cached; triplets costed {costed}")
        points = m.points
        D = rounded_distances(points)
        self.nearest = np.argsort(D, axis=1)[:, 1:min(5, len(points))]   # for prefetch jobs
        self.prefetch_rng = np.random.default_rng(self.seed)
        self.asked = set()
        gvr = Gvr(D, m.demand, m.capacity, GvrSettings(population=self.population),
                  seed=self.seed, **m.fleet)
        t0 = time.monotonic()

        def report(g, best, bought, hit_rate, elapsed):
            log.info(f"generation {g}/{self.generations}: best cost {best:.0f}, bought {bought} triplets, "
                     f"cache {len(self.cache.entries)} (hit rate {100 * hit_rate:.1f} %), {elapsed:.1f} s")
        best, _ = evolve_with_triplets(gvr, self.cache, self.buy, self.generations, report, points=points,
                                       turn_moves=m.router.turn_moves,
                                       joints_ok=joints_check(self.cache, points, self.joint_rule))
        self.cache.save()
        plan = self.plan_message(best, terrain_hash)
        self.plan_pub.publish(plan)
        log.info(f"plan published: {len(plan.routes)} routes, cost {plan.total_cost:.0f}, "
                 f"{time.monotonic() - t0:.1f} s, pool {self.pool.stats}")
        StatusWriter(self).send(READY, routes=len(plan.routes), cost=plan.total_cost, planning_s=time.monotonic() - t0,
                                cache_hit_rate=plan.cache_hit_rate, pool=asdict(self.pool.stats))
        return plan

    def _goal(self, key):
        a, b, c = (self.mission.points[i] for i in key)
        return triplet_goal(a, b, c, self.mission.weights, goal_seed(self.seed, key), key)

    def _next_prefetch(self):
        """A prefetch job for an idle planner (plan.prefetch_key), or None."""
        key = prefetch_key(self.nearest, self.prefetch_rng,
                           lambda k: k in self.cache or k in self.asked)
        if key is None:
            return None
        self.asked.add(key)
        return key, self._goal(key)

    def buy(self, keys):
        if not keys:
            return
        jobs = {key: self._goal(key) for key in keys}
        self.asked.update(keys)
        def progress(done, queued, flying):
            self.get_logger().info(f"triplets: {done} solved, {queued} pending, {flying} in flight")
        results, errors = self.pool.solve(jobs, progress=progress, prefetch=self._next_prefetch)
        for key, r in results.items():
            store_triplet(self.cache, key, [(p.x, p.y, p.z) for p in r.waypoints], r.mid_index,
                          (r.full_cost, r.half_cost, r.cost, r.risk, r.half_risk), zip(r.pareto_cost, r.pareto_risk),
                          self.vehicle, self.surface, self.mission.weights)
        for key, message in errors.items():
            self.get_logger().warn(f"triplet {key} cannot be planned ({message}); routes avoid it")
            self.cache.put(key, *unplannable_entry(self.mission.points, key))
        self.cache.save()

    def plan_message(self, best, terrain_hash):
        m = self.mission
        assembled = assemble_plan(best.routes, self.cache, m.points, m.subswarm_uavs, self.joint_rule,
                                  m.tot_targets)
        self.get_logger().info(f"joints between triplet paths: {assembled.joints} checked, "
                               f"{assembled.joints_repaired} repaired to the turn limit")
        ids = [int(t) for t in self.target_ids]
        plan = MissionPlan(mission_name=m.name, terrain_hash=terrain_hash, target_radius_m=m.target_radius_m,
                           tot_targets=[ids[t] for t in m.tot_targets], tot_time_s=m.tot_time_s,
                           depot=Point(x=m.depot[0], y=m.depot[1]),
                           targets=[Point(x=float(x), y=float(y)) for x, y in self.full_mission.targets],
                           generations=self.generations, cache_hit_rate=self.cache.hit_rate,
                           total_cost=assembled.total_cost, total_risk=assembled.total_risk)
        plan.header.frame_id = self.p["frame_id"]
        plan.grid = self.grid_msg
        plan.threats = [t for t in self.threats if not t.hidden]    # what the plan knows (pop-ups reveal in flight)
        plan.header.stamp = Time()      # sim time 0: the plan holds from the mission's start
        plan.triplets = [ParetoPoint(cost=t["cost"], risk=t["risk"], waypoints=[
            Point(x=p[0], y=p[1], z=p[2]) for p in t["waypoints"]]) for t in assembled.triplets]
        plan.fronts = [TripletFront(nodes=list(key), cost=[c for c, _ in t.get("front", [])],
                                    risk=[r for _, r in t.get("front", [])])
                       for key, t in zip(assembled.keys, assembled.triplets)]
        for r in assembled.routes:
            wps = [Waypoint(position=Point(x=p[0], y=p[1], z=p[2]), clearance=self.clearance,
                            target_id=ids[r.target_at[k]] if k in r.target_at else Waypoint.TARGET_NONE)
                   for k, p in enumerate(r.waypoints)]
            plan.routes.append(Route(subswarm_id=r.subswarm_id, num_uavs=r.num_uavs,
                                     target_ids=[ids[t] for t in r.target_ids], waypoints=wps, cost=r.cost,
                                     risk=r.risk, length_m=r.length_m,
                                     triplet_index=r.triplet_index))
        self._predict(plan)
        return plan

    def _predict(self, plan):
        """Each route's predicted figures (router/predicted.py): measured on the planner's
        layers, its duration flown by the formation's reference, as every agent flies it.
        Keeps the swarm the agents fly (self.setup: the in-flight router judges on it)."""
        routes, sizes, fly_over, timing = routes_from_plan(plan)
        formation = load_formation(self.p["formation_file"], {"NumInitUavs": int(sum(sizes))})
        self.setup = setup = build_swarm(formation, routes, (self.surface.elevation, self.grid), sizes, fly_over,
                                         timing)
        figures = predicted(self.surface, self.mission.weights, setup, routes, fly_over, self.mission.depot)
        for s, route in enumerate(plan.routes):
            f = figures[s]
            route.predicted = MeasuresOfMerit(path=f["length_m"], climb=f["climb"], detect=f["detect"], kill=f["kill"],
                                              terrain=f["hideability"])
            route.predicted_cost, route.predicted_duration_s = f["cost"], f["duration_s"]
            self.get_logger().info(f"route {s}: predicted cost {f['cost']:.0f} (length {f['length_m']:.0f} m, "
                                   f"climb {f['climb']:.0f}), home after {f['duration_s']:.0f} s")


def main(args=None):
    def planned():
        node = RouterNode()
        plan = node.run()
        return node, InFlightRouter(node, plan) if node.p["in_flight"] else None
    node, flight = node_or_exit(names.ROUTER, planned, (MissionError, SwarmInputError), args)
    # in flight: serve checkpoints; else keep the latched plan available
    spin_until_shutdown(node, (lambda: flight.spin(rclpy)) if flight is not None else (lambda: rclpy.spin(node)))


if __name__ == "__main__":
    main()
