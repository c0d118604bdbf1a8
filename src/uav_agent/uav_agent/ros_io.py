"""Messages <-> model arrays, and the QoS of the swarm topics (shared by agents, clock and
recorder so that they always match)."""
import numpy as np
from geometry_msgs.msg import Point
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from swarm_msgs.msg import NeighbourInfo, UavState

from . import model as m
from .agent import NeighbourState
from .formation import SwarmInputError

MODE_OF_STATUS = {m.STATUS_RETURNING: UavState.MODE_RETURNING, m.STATUS_FINISHED: UavState.MODE_FINISHED}


def state_qos(depth: int) -> QoSProfile:
    """UAV state topics: reliable and transient local, so a new neighbour subscription gets the
    latest states at once; deep enough that no state of an optimistic window is overwritten
    before its readers took it."""
    return QoSProfile(depth=depth, history=HistoryPolicy.KEEP_LAST,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


# /swarm/tick: the latest grant is latched, so a late agent still gets it.
TICK_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def ack_qos(num_uavs: int) -> QoSProfile:
    """/swarm/ack: each agent's latest ack is latched (the clock may start after the agents'
    ready acks); the reader keeps one ack of every agent of a burst."""
    return QoSProfile(depth=max(64, 2 * num_uavs), reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


EVENT_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)

PLAN_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def state_topic(uav: int) -> str:
    return f"/swarm/uav_{uav}/state"


class StateWriter:
    """Fills one reusable UavState message per agent (allocating 13 NeighbourInfo objects per
    message would dominate the agent's time)."""

    def __init__(self, uav: int, subswarm: int, step_s: float):
        self.msg = UavState()
        self.msg.uav_id = uav
        self.msg.subswarm_id = subswarm
        self.msg.header.frame_id = "map"
        self.step_s = step_s
        self.pool = [NeighbourInfo() for _ in range(m.MAX_NEIGHBOURS)]

    def fill(self, tick: int, epoch: int, state: np.ndarray, nb_ids, carried_pos, mode: int):
        msg = self.msg
        ns = int(round(tick * self.step_s * 1e9))
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 1_000_000_000)
        msg.tick = tick
        msg.epoch = epoch
        x, y, z, heading, climb, speed, vz = (float(v) for v in state[:7])
        p = msg.position
        p.x, p.y, p.z = x, y, z
        v = msg.velocity
        v.x, v.y, v.z = speed * np.cos(heading), speed * np.sin(heading), vz
        msg.heading, msg.climb_angle, msg.speed = heading, climb, speed
        msg.waypoint_index = int(state[m.WAYPOINT])
        msg.mode = MODE_OF_STATUS.get(state[m.STATUS], mode)
        used = self.pool[: len(nb_ids)]
        for info, uid, pos in zip(used, nb_ids, carried_pos):
            info.uav_id = int(uid)
            q = info.position
            q.x, q.y, q.z = float(pos[0]), float(pos[1]), float(pos[2])
        msg.neighbours = used
        return msg


def neighbour_state(msg: UavState) -> NeighbourState:
    nbs = msg.neighbours
    ids = np.fromiter((n.uav_id for n in nbs), dtype=np.int64, count=len(nbs))
    pos = np.array([(n.position.x, n.position.y, n.position.z) for n in nbs],
                   dtype=float).reshape(len(nbs), 3)
    p = msg.position
    return NeighbourState(int(msg.epoch), (p.x, p.y, p.z), ids, pos)


def routes_from_plan(plan):
    """(routes, sizes) of a MissionPlan: one waypoint list per sub-swarm route."""
    if not plan.routes:
        raise SwarmInputError(f"mission plan '{plan.mission_name}' has no routes")
    routes = [[(w.position.x, w.position.y) for w in r.waypoints] for r in plan.routes]
    sizes = [int(r.num_uavs) for r in plan.routes]
    return routes, sizes


def elevation_from_response(response):
    """(elevation array, Grid) of a GetTerrain response (include_layers=True)."""
    from terrain_server.grid import Grid
    g = response.grid
    data = np.asarray(response.elevation, dtype=np.float64)
    if data.size != g.rows * g.cols:
        raise SwarmInputError(f"GetTerrain: elevation has {data.size} values, expected "
                              f"{g.rows} x {g.cols}")
    grid = Grid(int(g.rows), int(g.cols), float(g.cell_size), float(g.origin_x), float(g.origin_y))
    return data.reshape(g.rows, g.cols), grid


def point(x, y, z) -> Point:
    return Point(x=float(x), y=float(y), z=float(z))
