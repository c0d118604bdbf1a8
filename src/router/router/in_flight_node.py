"""In flight, the glue between the ROS graph and the decider of a checkpoint: the router
node's router.inflight.InFlight (allocation central), or the world node's
router.consensus_flight.Consensus (allocation consensus: the leads decide, planning on board).

At every checkpoint tick the sim clock asks (/mission/checkpoint_request, with the UAVs still
live); the router judges the interval with the mission monitor over the references every agent
flies (the same SwarmSetup, built from the plan, the formation and the terrain) and the
terrain server's masks of every threat (pop-up ones too: the mission's truth), removes the
UAVs shot down (attrition) or lost, re-plans when a sub-swarm is gone, a target of
opportunity is found or a pop-up threat reveals itself (triplets bought from the planner
pool, told which pop-up threats are known; the 45 degree limit held from each sub-swarm's
pose), publishes the revision on
/mission/revisions (every revision kept) and then its verdict (/mission/checkpoint: the
revision in force, the UAVs lost). The clock grants the tick only after the verdict."""
import math
import time

import numpy as np
from geometry_msgs.msg import Point

from path_planner.problem import PlanningError
from path_planner.ros_convert import surface_from_response
from swarm_contracts import names
from swarm_contracts.qos import EVENT_QOS
from swarm_msgs.msg import Checkpoint, CheckpointRequest, MissionPlan, Route, UavLost, Waypoint
from terrain_server.client import fetch_terrain, layers_of
from terrain_server.errors import TerrainInputError
from uav_agent import model as m
from uav_agent.batch import checkpoint_steps
from uav_agent.revision import revise

from .consensus_flight import Consensus
from .goals import triplet_goal
from .inflight import InFlight, KnownSurfaces, avoid_margin, mission_layout
from .mission import MissionError
from .monitor import Monitor, World
from .replan import TripletPaths


class InFlightRouter:
    """node: the router node (its pool buys the triplets) or the world node (`on_board`: the
    planner core in process, as each lead plans its route: (weights, vehicle, settings))."""

    def __init__(self, node, plan: MissionPlan, on_board=None):
        self.node = node
        self.on_board = on_board
        self.plan = plan
        mission = node.full_mission
        # the router node's terrain (every threat's mask, pop-up threats too: the monitor's
        # truth) and the swarm the agents fly, as it built them for the plan
        try:
            layers = layers_of(node.terrain)
        except TerrainInputError as exc:
            raise MissionError(str(exc)) from None
        grid = node.grid
        self.clearance = float(node.terrain.clearance)
        self.threat_msgs = list(node.terrain.threats)
        self.setup = node.setup
        formation = self.setup.formation
        self.surfaces = KnownSurfaces(layers, avoid_margin(mission_layout(formation, mission.subswarm_uavs,
                                                                          mission.depot), grid.cell_size))
        hidden = np.array([t.hidden for t in layers.threats], dtype=bool)
        world = World(mission.targets, mission.hidden, mission.target_radius_m, mission.adaptive.sensor_range_m,
                      layers.threats, hidden, layers.threat_masked_agl, grid, self.clearance,
                      mission.adaptive.attrition, mission.adaptive.seed,
                      [e for e in mission.events if e.kind != "lose_subswarm" or e.subswarm < len(plan.routes)],
                      mission.search_areas)
        monitor = Monitor(world, checkpoint_steps(formation), formation.simTimeInterval)
        serving = {int(r.subswarm_id): list(r.target_ids) for r in plan.routes}
        self.cell_of = lambda x, y: _cell(grid, x, y)
        self.paths = {}                # revealed threats -> TripletPaths bought from the pool
        common = dict(replanning=mission.adaptive.replan, progress=node.get_logger().info,
                      exposure_for=self.surfaces.exposure, avoid_margin_m=self.surfaces.margin_m)
        if mission.adaptive.allocation == "consensus":
            self.inflight = Consensus(mission, monitor, serving, self._paths_for, grid.cell_size, mission.comms,
                                      layers.elevation, grid, **common)
        else:
            self.inflight = InFlight(mission, monitor, serving, self._paths_for, grid.cell_size, **common)
        self.revision_pub = node.create_publisher(MissionPlan, names.REVISIONS, EVENT_QOS)
        self.verdict_pub = node.create_publisher(Checkpoint, names.CHECKPOINT, EVENT_QOS)
        self.requests = []
        self.declared = []
        node.create_subscription(CheckpointRequest, names.CHECKPOINT_REQUEST, self.requests.append, EVENT_QOS)
        node.create_subscription(UavLost, names.LOST, lambda msg: self.declared.append(int(msg.uav_id)), EVENT_QOS)
        self.judged = 0
        node.get_logger().info(f"in flight: judging checkpoints every {formation.syncPeriod:g} s of sim time")

    def spin(self, rclpy):
        """Serve checkpoint requests until shut down (the pool spins the node while it buys)."""
        while rclpy.ok():
            rclpy.spin_once(self.node, timeout_sec=0.2)
            while self.requests:
                self.judge(self.requests.pop(0))

    def judge(self, request: CheckpointRequest):
        tick = int(request.tick)
        if tick <= self.judged:
            return                                  # a request already answered (history replay)
        self.judged = tick
        started = time.monotonic()
        flying = np.zeros(self.setup.num_uavs, dtype=bool)
        flying[[u for u in request.live if u < len(flying)]] = True
        declared, self.declared = self.declared, []
        decision = self.inflight.decide(tick, flying, self.setup, declared)
        number = len(self.inflight.revisions)
        if decision.revision is not None:
            self.setup = revise(self.setup, decision.revision)
            msg = self.revision_message(decision.revision)
            msg.replan_latency_s = time.monotonic() - started
            self.revision_pub.publish(msg)
            self.node.get_logger().info(f"plan revision {number} published for tick {tick} "
                                        f"({time.monotonic() - started:.2f} s after the request)")
        lost_causes = []
        for uav in decision.lost:
            kind = next((h.kind for h in decision.happened if uav in h.uavs), "lost")
            lost_causes.append(UavLost.CAUSE_THREAT if kind == "shot_down" else UavLost.CAUSE_EVENT)
        self.verdict_pub.publish(Checkpoint(tick=tick, plan_revision=number, lost_uavs=[int(u) for u in decision.lost],
                                            lost_causes=lost_causes))

    def revision_message(self, revision) -> MissionPlan:
        """The plan in force from the revision's tick: the take-off plan's fields, every route,
        the revised ones replaced (starting at their references' poses)."""
        base = self.plan
        known = sorted(self.inflight.monitor.known_threats)
        msg = MissionPlan(mission_name=base.mission_name, terrain_hash=base.terrain_hash, grid=base.grid,
                          threats=[self.threat_msgs[k] for k in known],
                          depot=base.depot, targets=base.targets, target_radius_m=base.target_radius_m,
                          revision=revision.number, in_force_tick=revision.tick, cause=revision.cause,
                          revised_subswarms=[r.subswarm for r in revision.routes],
                          gone_subswarms=list(revision.gone),
                          dropped_targets=[int(t) for t in self.inflight.dropped],
                          dropped_reasons=list(self.inflight.dropped.values()))
        msg.header = base.header
        new = {r.subswarm: r for r in revision.routes}
        for route in base.routes:
            s = int(route.subswarm_id)
            targets = self.inflight.serving.get(s, list(route.target_ids))
            if s in new:
                r = new[s]
                order = iter(Waypoint.SEARCH_AREA if t < 0 else t for t in self.inflight.ahead(s))
                wps = [Waypoint(position=Point(x=float(x), y=float(y), z=self._altitude(x, y)), clearance=self.clearance,
                                target_id=next(order, Waypoint.TARGET_NONE) if over else Waypoint.TARGET_NONE)
                       for (x, y), over in zip(r.waypoints, r.fly_over)]
                msg.routes.append(Route(subswarm_id=s, num_uavs=route.num_uavs, target_ids=targets, waypoints=wps,
                                        length_m=float(np.hypot(*np.diff(r.waypoints, axis=0).T).sum())))
            else:
                msg.routes.append(Route(subswarm_id=s, num_uavs=route.num_uavs, target_ids=targets,
                                        waypoints=route.waypoints, length_m=route.length_m))
        self.plan = msg
        return msg

    def _altitude(self, x, y):
        """A revised waypoint's z: the ground under it plus the layers' clearance (as the
        planner's waypoints have it), so that Foxglove draws the route in force above the terrain."""
        return float(m.ground(self.setup.terrain, self.setup.params, float(x), float(y))) + self.clearance

    def _paths_for(self, known):
        """router.replan's `paths` with the threats `known` known: the pool's planners are
        told which pop-up threats have revealed themselves."""
        revealed = self.surfaces.revealed(known)
        if revealed not in self.paths:
            if self.on_board is not None:       # the planner core in this process, as the batch engine's
                self.paths[revealed] = TripletPaths.in_process(self.surfaces(known), *self.on_board, self.node.seed)
            else:
                self.paths[revealed] = TripletPaths(lambda jobs: self._solve(jobs, revealed), self.cell_of,
                                                    self.node.seed)
        return self.paths[revealed].paths

    def _solve(self, jobs, revealed):
        """TripletPaths' solve through the planner pool."""
        goals = {key: triplet_goal(a, b, c, self.node.mission.weights, seed, key, revealed, self.surfaces.margin_m)
                 for key, (a, b, c, seed) in jobs.items()}
        results, errors = self.node.pool.solve(goals)
        out = {key: ([(p.x, p.y) for p in r.waypoints], int(r.mid_index)) for key, r in results.items()}
        out.update({key: PlanningError(message) for key, message in errors.items()})
        return out


def _cell(grid, x, y):
    """The planning grid's cell of (x, y), a PlanningError off the map (Surface.cell_of's rule)."""
    if not (math.isfinite(x) and math.isfinite(y)) or not bool(grid.contains(x, y)):
        raise PlanningError(f"point ({x:.1f}, {y:.1f}) m is off the map")
    row, col = grid.cell_of(x, y)
    return int(row), int(col)


def fetch_layers(node, service, timeout):
    """(GetTerrain response with every threat's layers, the planner's Surface of it) from the
    terrain server; a MissionError that says what is wrong."""
    try:
        response = fetch_terrain(node, service, timeout, include_layers=True)
        return response, surface_from_response(response)
    except (TerrainInputError, PlanningError) as exc:
        raise MissionError(str(exc)) from None

