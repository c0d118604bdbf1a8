"""Messages <-> model arrays (the QoS of the swarm topics lives in swarm_contracts.qos)."""
from typing import NamedTuple

import numpy as np

from swarm_contracts.names import state_topic  # noqa: F401  (the agents' and the recorder's name for it)
from swarm_msgs.msg import UavState, Waypoint

from . import model as m
from . import state_codec
from .agent import NeighbourState
from .formation import SwarmInputError
from .timing import Timing

MODE_OF_STATUS = {m.STATUS_RETURNING: UavState.MODE_RETURNING, m.STATUS_FINISHED: UavState.MODE_FINISHED}


def state_bytes(uav, subswarm, step_s, tick, epoch, state, nb_ids, carried_pos, mode) -> bytes:
    """A UAV's state at `tick` as a serialized UavState (see state_codec)."""
    heading, speed = float(state[m.HEADING]), float(state[m.SPEED])
    vx, vy, vz = float(state[m.VX]), float(state[m.VY]), float(state[m.VZ])
    return state_codec.write(
        uav, tick, epoch, state_codec.stamp_ns(tick, step_s), float(state[m.X]),
        float(state[m.Y]), float(state[m.Z]), vx, vy, vz, heading, float(state[m.CLIMB]), speed,
        subswarm, int(state[m.WAYPOINT]), MODE_OF_STATUS.get(state[m.STATUS], mode), nb_ids,
        carried_pos)


def neighbour_state(payload) -> NeighbourState:
    """What the model reads of a received state: serialized bytes of our layout (read in
    place) or a UavState message (another writer's layout, deserialized by rclpy)."""
    if isinstance(payload, NeighbourState):
        return payload
    return NeighbourState(*state_codec.read_neighbour_view(payload))


def message_view(msg: UavState) -> NeighbourState:
    nbs = msg.neighbours
    ids = np.fromiter((n.uav_id for n in nbs), dtype=np.int64, count=len(nbs))
    pos = np.array([(n.position.x, n.position.y, n.position.z) for n in nbs],
                   dtype=float).reshape(len(nbs), 3)
    p = msg.position
    return NeighbourState((p.x, p.y, p.z), ids, pos)


def message_defect(msg: UavState, uav: int, num_uavs: int):
    """state_codec.defect for a state in another writer's layout (deserialized by rclpy)."""
    p = msg.position
    if msg.uav_id != uav:
        return "uav_id is not the topic's"
    if not all(np.isfinite((p.x, p.y, p.z))):
        return "position not finite"
    if len(msg.neighbours) > m.MAX_NEIGHBOURS:
        return "more than 13 neighbours"
    view = message_view(msg)
    if len(view.carried_ids) and (view.carried_ids.max() >= num_uavs or not np.isfinite(view.carried_pos).all()):
        return "carried neighbour not in the swarm or not finite"
    return None


class StateRecord(NamedTuple):
    """What the recorder, the report and the harness read of a UAV's state."""
    uav: int
    tick: int
    epoch: int
    x: float                # map metres (ENU)
    y: float
    z: float
    heading: float          # rad
    subswarm: int
    waypoint: int           # index of the route waypoint it flies to
    mode: int               # UavState.MODE_*


def state_record(data: bytes) -> StateRecord:
    """The StateRecord of a serialised UavState: our layout read directly (state_codec), any
    other through rclpy."""
    rec = state_codec.read_record(data)
    if rec is not None:
        return StateRecord(*rec)
    from rclpy.serialization import deserialize_message
    m = deserialize_message(data, UavState)
    return StateRecord(m.uav_id, m.tick, m.epoch, m.position.x, m.position.y, m.position.z, m.heading, m.subswarm_id,
                       m.waypoint_index, m.mode)


def routes_from_plan(plan):
    """(routes, sizes, fly_over, timing) of a MissionPlan: one waypoint list per sub-swarm
    route; per route a flag per waypoint, True at the waypoints that serve a target; and the
    plan's time on target (timing.Timing, None without one)."""
    if not plan.routes:
        raise SwarmInputError(f"mission plan '{plan.mission_name}' has no routes")
    depot = (plan.depot.x, plan.depot.y)
    routes, fly_over, timed = [], [], []
    tot = set(plan.tot_targets)
    for r in plan.routes:
        points = [(w.position.x, w.position.y) for w in r.waypoints]
        over = [w.target_id != Waypoint.TARGET_NONE for w in r.waypoints]
        on_time = [w.target_id in tot for w in r.waypoints]
        # every sub-swarm takes off from and returns to the mission's depot itself (the
        # planner's paths start and end at the centre of the depot's cell)
        if not points or np.hypot(points[0][0] - depot[0], points[0][1] - depot[1]) > 1.0:
            points.insert(0, depot)
            over.insert(0, False)
            on_time.insert(0, False)
        if np.hypot(points[-1][0] - depot[0], points[-1][1] - depot[1]) > 1.0:
            points.append(depot)
            over.append(False)
            on_time.append(False)
        routes.append(points)
        fly_over.append(over)
        timed.append(on_time)
    sizes = [int(r.num_uavs) for r in plan.routes]
    timing = Timing(timed, plan.tot_time_s, plan.target_radius_m) if tot else None
    return routes, sizes, fly_over, timing


def revision_from_plan(plan):
    """The revision.Revision of a MissionPlan on /mission/revisions: the routes of its revised
    sub-swarms as they are (they start at their references' poses, not at the depot), flown
    over at their targets."""
    from .revision import Revision, RouteRevision
    revised = set(plan.revised_subswarms)
    routes = []
    for r in plan.routes:
        if r.subswarm_id not in revised:
            continue
        xy = np.array([(w.position.x, w.position.y) for w in r.waypoints], dtype=float).reshape(-1, 2)
        over = np.array([w.target_id != Waypoint.TARGET_NONE for w in r.waypoints], dtype=bool)
        routes.append(RouteRevision(int(r.subswarm_id), xy, over))
    if len(routes) != len(revised):
        raise SwarmInputError(f"plan revision {plan.revision}: routes of sub-swarms {sorted(revised)} expected, "
                              f"{len(routes)} found")
    return Revision(int(plan.revision), int(plan.in_force_tick), tuple(routes), plan.cause,
                    tuple(int(s) for s in plan.gone_subswarms))


def elevation_from_response(response):
    """(elevation array, Grid) of a GetTerrain response (include_layers=True)."""
    from terrain_server.client import grid_of
    g = response.grid
    data = np.asarray(response.elevation, dtype=np.float64)
    if data.size != g.rows * g.cols:
        raise SwarmInputError(f"GetTerrain: elevation has {data.size} values, expected "
                              f"{g.rows} x {g.cols}")
    return data.reshape(g.rows, g.cols), grid_of(g)
