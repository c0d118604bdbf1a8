"""world node: the simulator's truth in flight and the leads' consensus, with no router in
the loop (a mission with `adaptive.allocation: consensus`).

It takes the terrain from the terrain server (every threat's mask, pop-up ones too: the
world's truth), the mission file, and the router's latched plan (the take-off plan: after it
the router may go), builds the swarm the agents fly as the router does, and judges the sim
clock's checkpoints (/mission/checkpoint_request): the world's events (attrition, pop-up
threats, targets found, scripted losses: router.monitor) told each to the sub-swarm that
perceives it, and the leads' decisions (router.consensus_flight: CBBA over the mission's
`comms:` links, each lead planning its route with the planner core on board, as no pool on
the ground is reachable in flight), published as plan revisions (/mission/revisions) before
the verdict (/mission/checkpoint). The batch engine flies the same code
(swarm_bringup.adaptive, policy consensus), so both decide the same at the same tick.

The leads' on-board computers are simulated here, one process for all of them, each lead's
knowledge kept apart (what it perceived or was told); the information check
(Consensus.information_violations) proves no decision used anything else."""
from dataclasses import asdict, dataclass

import rclpy
from rclpy.node import Node

from path_planner.config import load_planner_yaml
from swarm_contracts import names, timeouts
from swarm_contracts.parameters import declare, setting
from swarm_contracts.qos import LATCHED_QOS
from swarm_contracts.status import READY, StatusWriter, node_or_exit, spin_until_shutdown
from swarm_msgs.msg import MissionPlan
from terrain_server.client import grid_of
from uav_agent.formation import SwarmInputError, load_formation
from uav_agent.ros_io import routes_from_plan
from uav_agent.swarm import build_swarm

from .in_flight_node import InFlightRouter, fetch_layers
from .mission import MissionError, check_mission, load_mission


@dataclass(frozen=True)
class WorldNodeSettings:
    mission_file: str = setting("config/missions/default.yaml", "mission YAML or GeoJSON (allocation consensus)")
    formation_file: str = setting("", "the formation the agents fly (empty: the defaults, as config/formation.yaml)")
    planner_file: str = setting("config/planner.yaml", "the planner core's settings, as the pool's planners have them")
    terrain_service: str = setting(names.GET_TERRAIN, "GetTerrain service: the layers of every threat")
    terrain_timeout: float = setting(timeouts.TERRAIN_S, "seconds to wait for the terrain server")
    plan_timeout: float = setting(timeouts.TERRAIN_S, "seconds to wait for the router's latched plan")


class WorldNode(Node):
    def __init__(self):
        super().__init__(names.WORLD)
        self.p = asdict(declare(self, WorldNodeSettings))
        check_mission(self.p["mission_file"])
        self.terrain, self.surface = fetch_layers(self, self.p["terrain_service"], self.p["terrain_timeout"])
        response = self.terrain
        self.grid = grid_of(response.grid)
        self.full_mission = mission = load_mission(self.p["mission_file"], self.grid)
        if mission.adaptive.allocation != "consensus":
            raise MissionError(f"mission {mission.name}: adaptive.allocation is {mission.adaptive.allocation!r}; "
                               "the world node decides only by consensus (central: the router node in flight)")
        self.seed = mission.router.seed            # the goal seeds of the triplets, as the batch engine's
        self.plans = []
        self.create_subscription(MissionPlan, names.PLAN, self.plans.append, LATCHED_QOS)

    def wait_for_plan(self) -> MissionPlan:
        log = self.get_logger()
        log.info(f"waiting for the take-off plan on {names.PLAN}")
        end = self.get_clock().now().nanoseconds + int(self.p["plan_timeout"] * 1e9)
        while rclpy.ok() and not self.plans:
            rclpy.spin_once(self, timeout_sec=0.2)
            if self.get_clock().now().nanoseconds > end:
                raise MissionError(f"no plan on {names.PLAN} after {self.p['plan_timeout']:.0f} s")
        plan = self.plans[0]
        routes, sizes, fly_over, timing = routes_from_plan(plan)
        formation = load_formation(self.p["formation_file"], {"NumInitUavs": int(sum(sizes))})
        self.setup = build_swarm(formation, routes, (self.surface.elevation, self.grid), sizes, fly_over, timing)
        settings, vehicle, _ = load_planner_yaml(self.p["planner_file"], formation)
        self.on_board = (self.full_mission.weights, vehicle, settings)
        log.info(f"take-off plan: {len(plan.routes)} sub-swarms; the leads decide by consensus over "
                 f"comms {self.full_mission.comms}")
        return plan


def main(args=None):
    def started():
        node = WorldNode()
        plan = node.wait_for_plan()
        flight = InFlightRouter(node, plan, on_board=node.on_board)
        StatusWriter(node).send(READY, subswarms=len(plan.routes))
        return node, flight
    node, flight = node_or_exit(names.WORLD, started, (MissionError, SwarmInputError), args)
    spin_until_shutdown(node, lambda: flight.spin(rclpy))


if __name__ == "__main__":
    main()
