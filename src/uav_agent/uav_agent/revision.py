"""Plan revisions in flight (no ROS): a revision replaces the routes of some sub-swarms from a
tick on. Every agent and the batch engine apply the same revision at the same tick with
these rules, so they keep flying the same trajectories.

- A revised route starts where the sub-swarm's reference is at the revision's tick, with the
  heading it has there (`reference_pose`); its new reference is flown from that pose with the
  formation's turn limits, so the switch is continuous in position and heading.
- Every sub-swarm's table is spliced at the tick: rows before it stay as flown (their
  waypoint index cleared for a revised sub-swarm, since it indexes the old route), rows from
  it on are the new reference (revised) or the old one (unrevised). The altitude bands of the
  sub-swarms still flying are deconflicted again over the tails; a band flown at the tick is
  left at the band climb rate, never dropped at once.
- At the tick, the members of a revised sub-swarm are on the new route's first leg
  (`switch_states`): waypoint 1, flying (a returning sub-swarm may be given new targets).
"""
import math
from dataclasses import dataclass, field, replace

import numpy as np

from . import model as m
from .formation import SwarmInputError
from .reference import centred_slots, deconflict, formation_floor, share_floors, sub_swarm_reference
from .swarm import SwarmSetup, clean_route, subswarm_body


@dataclass(frozen=True)
class RouteRevision:
    subswarm: int
    waypoints: np.ndarray        # (k, 2) map metres; the first is the reference's pose at the tick
    fly_over: np.ndarray         # (k,) bool: a target, flown over


@dataclass(frozen=True)
class Revision:
    number: int                  # 1, 2, ... (0 is the take-off plan)
    tick: int                    # in force from this tick
    routes: tuple                # RouteRevision of each revised sub-swarm
    cause: str = ""
    gone: tuple = field(default=())   # sub-swarms with no UAV left (kept out of deconfliction)


def reference_pose(setup: SwarmSetup, subswarm: int, tick: int):
    """(x, y, heading) of sub-swarm `subswarm`'s reference at `tick` (plan knowledge)."""
    ref = setup.refs[subswarm, : setup.ref_len[subswarm]]
    x, y, heading, _ = m.ref_at(ref, tick)
    return float(x), float(y), float(heading)


def revise(setup: SwarmSetup, revision: Revision) -> SwarmSetup:
    """The set-up flown from revision.tick on (a new SwarmSetup; `setup` is not changed)."""
    f = setup.formation
    if not revision.routes:
        return setup             # only what is gone and dropped changed: every sub-swarm flies on as it was
    if not f.slot_rules:
        raise SwarmInputError("plan revisions need rules: slot (the thesis rules fly no reference)")
    tick = int(revision.tick)
    count = len(setup.route_len)
    new_routes = {}
    for r in revision.routes:
        if not 0 <= r.subswarm < count:
            raise SwarmInputError(f"revision {revision.number}: sub-swarm {r.subswarm} is not one of 0..{count - 1}")
        xy, over = clean_route(r.waypoints, f"revision {revision.number}, sub-swarm {r.subswarm}", r.fly_over)
        x, y, heading = reference_pose(setup, r.subswarm, tick)
        if math.hypot(xy[0, 0] - x, xy[0, 1] - y) > 1.0:
            raise SwarmInputError(f"revision {revision.number}, sub-swarm {r.subswarm}: the route starts at "
                                  f"{xy[0].tolist()}, not where its reference is at tick {tick} ({x:.1f}, {y:.1f})")
        new_routes[r.subswarm] = (xy, over, heading)
    dt = f.simTimeInterval
    tails, slots, ends, spliced = [], [], [], []
    for s in range(count):
        old = setup.refs[s, : setup.ref_len[s]].copy()
        body = subswarm_body(setup.layout, s)
        fore, lane, _ = centred_slots(body)
        if s in new_routes:
            xy, over, heading = new_routes[s]
            cruise = setup.timing.cruise[s] if setup.timing is not None else f.uavSpeed
            tail, end, fore, lane = sub_swarm_reference(f, xy, over, body, cruise, heading)
            old[:, m.R_WAYPOINT] = 0.0
            head = old[: min(tick, len(old))]
            if len(head) < tick:                    # the old reference ended: straight on, as ref_at flies
                head = np.vstack([head, [_row_after(old, t) for t in range(len(head), tick)]])
        else:
            head = old[: min(tick, len(old))]
            tail = old[tick:] if tick < len(old) else np.array([_row_after(old, tick)])
            end = len(tail)
        tails.append(tail.copy())
        spliced.append(head)
        gone = s in revision.gone or not np.any(setup.layout.subswarm == s)
        slots.append((np.zeros(0), np.zeros(0)) if gone else (fore, lane))
        ends.append(end)
    band_height = (f.swarmHeight - 1) * f.b / 2.0 + f.b
    held = [float(t[0, m.R_BAND]) for t in tails]
    for t in tails:
        t[:, m.R_BAND] = 0.0
    conflicts, levels, windows = deconflict(tails, slots, ends, f.b, band_height, f.bandClimbRate, dt)
    climb = min(f.maxClimbRate, f.uavSpeed * math.sin(math.radians(f.maxFlightPathAngle)))
    horizon = f.terrainHorizon if f.fixed_wing else f.terrainLookahead
    for s, (t, (fore, lane)) in enumerate(zip(tails, slots)):
        if s in new_routes and len(fore):
            formation_floor(t, fore, lane, setup.terrain, setup.params, horizon, climb)
        leave = np.maximum(0.0, held[s] - f.bandClimbRate * dt * np.arange(len(t)))
        t[:, m.R_BAND] = np.maximum(t[:, m.R_BAND], leave)
    share_floors(tails, windows)
    tables = [np.vstack([h, t]) for h, t in zip(spliced, tails)]
    ref_len = np.array([len(t) for t in tables], dtype=np.int64)
    refs = np.zeros((count, int(ref_len.max()), m.REF_SIZE))
    for s, t in enumerate(tables):
        refs[s, : len(t)] = t
    width = max(setup.routes.shape[1], max((len(v[0]) for v in new_routes.values()), default=0))
    routes = np.zeros((count, width, 3))
    routes[:, : setup.routes.shape[1]] = setup.routes
    route_len = setup.route_len.copy()
    turn = math.radians(f.turnAngle)
    for s, (xy, _, _) in new_routes.items():
        routes[s] = 0.0
        routes[s, : len(xy), :2] = xy
        routes[s, : len(xy), 2] = m.turn_flags(np.ascontiguousarray(xy), turn)
        route_len[s] = len(xy)
    return replace(setup, routes=routes, route_len=route_len, refs=refs, ref_len=ref_len,
                   conflicts=conflicts, band_levels=levels)


def _row_after(ref, tick):
    """The reference row at a tick past the table's end, as model.ref_at flies it."""
    x, y, heading, _ = m.ref_at(ref, tick)
    row = ref[-1].copy()
    row[m.R_X], row[m.R_Y], row[m.R_HEADING] = x, y, heading
    return row


def switch_state(state, subswarm: int, revision: Revision) -> None:
    """In place, at the revision's tick: a UAV of a revised sub-swarm that still flies is on
    its new route's first leg."""
    if state[m.STATUS] != m.STATUS_FINISHED and any(r.subswarm == subswarm for r in revision.routes):
        state[m.WAYPOINT] = 1.0
        state[m.STATUS] = m.STATUS_FLYING


def switch_states(states, setup: SwarmSetup, revision: Revision) -> None:
    """switch_state for every UAV of the swarm (the batch engine)."""
    for uav in range(states.shape[0]):
        switch_state(states[uav], int(setup.layout.subswarm[uav]), revision)
