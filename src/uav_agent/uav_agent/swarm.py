"""Everything both the agents and the batch engine derive from the formation, the routes and
the terrain: parameter vector, route tables, initial states and initial neighbourhoods.
Each agent builds the same SwarmSetup from the same inputs (the plan is global knowledge),
so its initial state is exactly the batch engine's."""
from dataclasses import dataclass
import math

import numba as nb
import numpy as np

from . import model as m
from .formation import Formation, Layout, SwarmInputError, layout
from .reference import deconflict, end_tick, fly_reference, formation_floor, share_floors, turn_limits


@dataclass
class SwarmSetup:
    formation: Formation
    params: np.ndarray          # model parameter vector
    layout: Layout
    routes: np.ndarray          # (sub-swarms, max waypoints, 3): x, y, turn flag
    route_len: np.ndarray       # (sub-swarms,) waypoints per route
    terrain: np.ndarray         # float64 elevation grid (1 x 1 zeros when flat)
    states: np.ndarray          # (n, STATE_SIZE) initial states
    nb_ids: np.ndarray          # (n, 13) int64 initial neighbourhoods (oracle over the plan)
    nb_req: np.ndarray          # (n, 13) required separations, m
    nb_count: np.ndarray        # (n,) int64
    carried_pos: np.ndarray     # (n, 13, 3) neighbour positions each initial state carries
    refs: np.ndarray            # (sub-swarms, ticks, REF_SIZE) reference tables (slot rules)
    ref_len: np.ndarray         # (sub-swarms,) rows of each table
    conflicts: list             # (sub-swarm, sub-swarm, ticks) deconflicted by altitude bands
    band_levels: list           # altitude band level of each sub-swarm (0 = set altitude)

    @property
    def num_uavs(self) -> int:
        return self.states.shape[0]

    @property
    def subswarm(self) -> np.ndarray:
        return self.layout.subswarm

    def route_of(self, uav: int):
        s = self.layout.subswarm[uav]
        return self.routes[s], int(self.route_len[s])

    def ref_of(self, uav: int) -> np.ndarray:
        s = self.layout.subswarm[uav]
        return self.refs[s, : self.ref_len[s]]


def clean_route(points, where: str, fly_over=None):
    """(m, 2) float array of a route without repeated points; at least two waypoints. With
    fly_over (a flag per given point), also the flags of the points kept (a dropped repeat
    passes its flag to the point it repeats)."""
    try:
        xy = np.asarray(points, dtype=float).reshape(-1, 2) if len(points) else np.zeros((0, 2))
    except (TypeError, ValueError) as exc:
        raise SwarmInputError(f"{where}: waypoints must be [x, y] pairs in metres ({exc})") from None
    if not np.all(np.isfinite(xy)):
        raise SwarmInputError(f"{where}: waypoints must be finite numbers")
    keep = np.ones(len(xy), dtype=bool)
    keep[1:] = np.hypot(*(xy[1:] - xy[:-1]).T) > 1e-6
    if len(xy[keep]) < 2:
        raise SwarmInputError(f"{where}: a route needs at least two distinct waypoints")
    if fly_over is None:
        return xy[keep]
    if len(fly_over) != len(xy):
        raise SwarmInputError(f"{where}: {len(fly_over)} fly-over flags for {len(xy)} waypoints")
    flags = np.logical_or.reduceat(np.asarray(fly_over, dtype=bool), np.flatnonzero(keep))
    return xy[keep], flags


def build_swarm(formation: Formation, routes_xy, terrain=None, sizes=None, fly_over=None) -> SwarmSetup:
    """routes_xy: one waypoint list per sub-swarm, all starting at the depot; terrain: None
    (flat) or (elevation array, Grid); sizes: UAVs per sub-swarm (default percentPath);
    fly_over: per route a flag per waypoint, True where the formation's centre must pass over
    the waypoint itself (a target) rather than round it (slot rules)."""
    formation.validate()
    if fly_over is None:
        fly_over = [np.zeros(len(r), dtype=bool) for r in routes_xy]
    if len(fly_over) != len(routes_xy):
        raise SwarmInputError(f"fly-over flags for {len(fly_over)} routes, but {len(routes_xy)} routes")
    cleaned = [clean_route(r, f"route of sub-swarm {i}", f) for i, (r, f) in enumerate(zip(routes_xy, fly_over))]
    routes_xy, fly_over = [c[0] for c in cleaned], [c[1] for c in cleaned]
    if sizes is None:
        if len(formation.percentPath) != len(routes_xy):
            raise SwarmInputError(f"percentPath has {len(formation.percentPath)} shares but there "
                                  f"are {len(routes_xy)} routes")
        sizes = formation.subswarm_sizes()
    sizes = [int(s) for s in sizes]
    if len(sizes) != len(routes_xy) or sum(sizes) < 1 or min(sizes) < 0:
        raise SwarmInputError(f"sub-swarm sizes {sizes} do not match {len(routes_xy)} routes")
    depot = routes_xy[0][0]
    for i, r in enumerate(routes_xy):
        if np.hypot(*(r[0] - depot)) > 1.0:
            raise SwarmInputError(f"route of sub-swarm {i} starts at {r[0].tolist()}, not at the "
                                  f"depot {depot.tolist()} where the swarm takes off")
    params = formation.params(terrain)
    elevation = (np.ascontiguousarray(terrain[0], dtype=np.float64) if terrain is not None
                 else np.zeros((1, 1)))
    lay = layout(formation, sizes)
    turn = math.radians(formation.turnAngle)
    table = np.zeros((len(routes_xy), max(len(r) for r in routes_xy), 3))
    for i, r in enumerate(routes_xy):
        table[i, : len(r), :2] = r
        table[i, : len(r), 2] = m.turn_flags(np.ascontiguousarray(r), turn)
    route_len = np.array([len(r) for r in routes_xy], dtype=np.int64)

    n = int(sum(sizes))
    states = np.zeros((n, m.STATE_SIZE))
    if formation.slot_rules:
        refs, ref_len, conflicts, levels = _slot_start(formation, params, routes_xy, fly_over, lay,
                                                       states, elevation)
    else:
        refs, ref_len, conflicts, levels = np.zeros((len(sizes), 1, m.REF_SIZE)), np.ones(
            len(sizes), dtype=np.int64), [], [0] * len(sizes)
        _sausage_start(formation, routes_xy, lay, states)
    for i in range(n):
        floor = 0.0 if formation.slot_rules else m.ground(elevation, params, states[i, m.X],
                                                          states[i, m.Y])
        states[i, m.Z] += floor + formation.swarmAltitude + lay.layer_z[i]
    states[:, m.REF_HEADING] = states[:, m.HEADING]
    states[:, m.WAYPOINT] = 1
    states[:, m.LAYER_Z] = lay.layer_z
    alive = np.ones(n, dtype=np.bool_)
    nb_ids, nb_req, nb_count = oracle_neighbours(states, alive, lay.subswarm,
                                                 formation.sameSubswarmNeighbours, params)
    carried = gather_positions(states, nb_ids, nb_count)
    return SwarmSetup(formation, params, lay, table, route_len, elevation, states, nb_ids,
                      nb_req, nb_count, carried, refs, ref_len, conflicts, levels)


def _sausage_start(formation, routes_xy, lay, states):
    """Thesis rules: the whole swarm behind the depot along the lead route's first leg, each
    UAV on its lane (its lateral slot offset)."""
    depot, lead = routes_xy[0][0], routes_xy[0]
    h0 = math.atan2(lead[1, 1] - lead[0, 1], lead[1, 0] - lead[0, 0])
    ch, sh = math.cos(h0), math.sin(h0)
    states[:, m.X] = depot[0] + ch * lay.body[:, 0] - sh * lay.body[:, 1]
    states[:, m.Y] = depot[1] + sh * lay.body[:, 0] + ch * lay.body[:, 1]
    states[:, m.HEADING] = h0
    states[:, m.SPEED] = formation.uavSpeed
    states[:, m.AIRSPEED] = formation.uavSpeed
    states[:, m.VX] = ch * formation.uavSpeed
    states[:, m.VY] = sh * formation.uavSpeed
    states[:, m.LANE] = lay.lane


def _slot_start(formation, params, routes_xy, fly_over, lay, states, elevation):
    """Slot rules: each sub-swarm's designed slots are its sausage rows about their centre;
    its reference starts as far behind the depot, along its own first leg, as its centre
    lies behind the lead row, so the sub-swarms pass the depot in the sausage's order, each
    already on its own route. Fills the initial states (the UAVs in their slots, flying the
    slot's velocity, at the set altitude over the formation's floor); returns the reference
    tables and the deconfliction."""
    f = formation
    dt = f.simTimeInterval
    low, high = f.airspeed_range()
    wind = math.hypot(f.windEast, f.windNorth)
    margin = f.turnSpeedMargin + 2.0 * f.gustAmplitude + 0.3 * wind
    tables, slots, ends = [], [], []
    for s, (route, over) in enumerate(zip(routes_xy, fly_over)):
        members = np.flatnonzero(lay.subswarm == s)
        body = lay.body[members] if len(members) else np.zeros((1, 3))
        # The formation turns about its centre row on the route: fore-aft offsets from the
        # middle of the sub-swarm, lateral ones as the lattice has them (the sub-swarms'
        # lattices keep meshing where they fly one after another).
        centre = 0.5 * (body[:, 0].max() + body[:, 0].min())
        fore, lane = body[:, 0] - centre, body[:, 1].copy()
        kappa_max, kappa_rate = turn_limits(fore, lane, f.uavSpeed, low + margin, high - margin,
                                            math.radians(f.maxBank), f.maxAccel)
        first = route[1] - route[0]
        first = first / np.hypot(*first)
        behind = max(-centre, 0.0)
        points = route if behind < 1.0 else np.vstack([route[0] - behind * first, route])
        over = over if behind < 1.0 else np.concatenate([[False], over])
        length = float(np.hypot(*np.diff(points, axis=0).T).sum())
        beyond = float(fore.max() - fore.min()) + 2000.0
        max_ticks = int((length + beyond) / (0.5 * f.uavSpeed) / dt) + 10
        table, last_leg = fly_reference(np.ascontiguousarray(points), np.ascontiguousarray(over),
                                        math.radians(f.flyOverAngle),
                              kappa_max, kappa_rate, f.uavSpeed, f.windEast, f.windNorth, dt,
                              beyond, max_ticks)
        last = route[-1] - route[-2]
        ends.append(end_tick(table, last_leg, route[-1], last / np.hypot(*last), fore))
        tables.append(table)
        slots.append((fore, lane))
        if len(members):
            states[members, m.FORE] = fore
            states[members, m.LANE] = lane
    band_height = (f.swarmHeight - 1) * f.b / 2.0 + f.b
    conflicts, levels, windows = deconflict(tables, slots, ends, f.b, band_height, f.bandClimbRate, dt)
    climb = min(f.maxClimbRate, f.uavSpeed * math.sin(math.radians(f.maxFlightPathAngle)))
    horizon = f.terrainHorizon if f.fixed_wing else f.terrainLookahead
    for table, (fore, lane) in zip(tables, slots):
        formation_floor(table, fore, lane, elevation, params, horizon, climb)
    share_floors(tables, windows)
    ref_len = np.array([len(t) for t in tables], dtype=np.int64)
    refs = np.zeros((len(tables), int(ref_len.max()), m.REF_SIZE))
    for s, t in enumerate(tables):
        refs[s, : len(t)] = t
    for i in range(states.shape[0]):
        ref = refs[lay.subswarm[i], : ref_len[lay.subswarm[i]]]
        x0, y0, base = m.slot_position(ref, 0, states[i, m.FORE], states[i, m.LANE])
        x1, y1, _ = m.slot_position(ref, 1, states[i, m.FORE], states[i, m.LANE])
        vx, vy = (x1 - x0) / dt, (y1 - y0) / dt
        wx, wy = m.wind(params, x0, y0, 0.0)
        states[i, m.X], states[i, m.Y], states[i, m.Z] = x0, y0, base
        states[i, m.VX], states[i, m.VY] = vx, vy
        states[i, m.SPEED] = math.hypot(vx, vy)
        if f.fixed_wing:
            states[i, m.HEADING] = math.atan2(vy - wy, vx - wx)
            states[i, m.AIRSPEED] = math.hypot(vx - wx, vy - wy)
        else:
            states[i, m.HEADING] = math.atan2(vy, vx)
            states[i, m.AIRSPEED] = states[i, m.SPEED]
    return refs, ref_len, conflicts, levels


@nb.njit(cache=True)
def oracle_neighbours(states, alive, subswarm, same_subswarm, params):
    """Every UAV's neighbourhood with global knowledge (Kadrovach's model): all live UAVs
    within range are candidates. Used for the initial neighbourhoods, for the offline metrics
    of 5.3.1 and as the batch engine's comparison option."""
    n = states.shape[0]
    ids = np.full((n, m.MAX_NEIGHBOURS), -1, dtype=np.int64)
    req = np.zeros((n, m.MAX_NEIGHBOURS))
    count = np.zeros(n, dtype=np.int64)
    cand_ids = np.empty(n, dtype=np.int64)
    cand_pos = np.empty((n, 3))
    reach = params[m.P_RANGE]
    for i in range(n):
        if not alive[i]:
            continue
        c = 0
        for j in range(n):
            if j == i or not alive[j] or (same_subswarm and subswarm[j] != subswarm[i]):
                continue
            dx = states[j, m.X] - states[i, m.X]
            dy = states[j, m.Y] - states[i, m.Y]
            dz = states[j, m.Z] - states[i, m.Z]
            if dx * dx + dy * dy + dz * dz > reach * reach:
                continue
            cand_ids[c] = j
            cand_pos[c, 0] = states[j, m.X]
            cand_pos[c, 1] = states[j, m.Y]
            cand_pos[c, 2] = states[j, m.Z]
            c += 1
        count[i] = m.select_neighbours(states[i], cand_ids, cand_pos, c, params, ids[i], req[i])
    return ids, req, count


@nb.njit(cache=True)
def gather_positions(states, nb_ids, nb_count):
    """(n, 13, 3) positions of each UAV's neighbours in `states`."""
    n = states.shape[0]
    out = np.zeros((n, m.MAX_NEIGHBOURS, 3))
    for i in range(n):
        for j in range(nb_count[i]):
            u = nb_ids[i, j]
            out[i, j, 0] = states[u, m.X]
            out[i, j, 1] = states[u, m.Y]
            out[i, j, 2] = states[u, m.Z]
    return out
