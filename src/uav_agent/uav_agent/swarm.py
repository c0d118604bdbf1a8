"""Everything both the agents and the batch engine derive from the formation, the routes and
the terrain: parameter vector, route tables, initial states and initial neighbourhoods.
Each agent builds the same SwarmSetup from the same inputs (the plan is global knowledge),
so its initial state is exactly the batch engine's."""
import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from . import model as m
from .formation import Formation, Layout, SwarmInputError, layout
from .grid_index import cell_index
from .reference import deconflict, formation_floor, share_floors, sub_swarm_reference
from .timing import TimedRoutes, Timing, time_routes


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
    timing: TimedRoutes = None  # time on target: each sub-swarm's cruise, stretch, planned arrival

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


def clean_route(points, where: str, *flags):
    """(m, 2) float array of a route without repeated points; at least two waypoints. With
    flag lists (a flag per given point), also the flags of the points kept (a dropped repeat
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
    if not flags:
        return xy[keep]
    kept = []
    for f in flags:
        if len(f) != len(xy):
            raise SwarmInputError(f"{where}: {len(f)} waypoint flags for {len(xy)} waypoints")
        kept.append(np.logical_or.reduceat(np.asarray(f, dtype=bool), np.flatnonzero(keep)))
    return (xy[keep], *kept)


def build_swarm(formation: Formation, routes_xy, terrain=None, sizes=None, fly_over=None,
                timing=None) -> SwarmSetup:
    """routes_xy: one waypoint list per sub-swarm, all starting at the depot; terrain: None
    (flat) or (elevation array, Grid); sizes: UAVs per sub-swarm (default percentPath);
    fly_over: per route a flag per waypoint, True where the formation's centre must pass over
    the waypoint itself (a target) rather than round it (slot rules); timing: a
    timing.Timing (time on target, slot rules)."""
    formation.validate()
    none = [np.zeros(len(r), dtype=bool) for r in routes_xy]
    fly_over = none if fly_over is None else fly_over
    timed = none if timing is None else timing.targets
    for name, flags in (("fly-over", fly_over), ("timed-target", timed)):
        if len(flags) != len(routes_xy):
            raise SwarmInputError(f"{name} flags for {len(flags)} routes, but {len(routes_xy)} routes")
    cleaned = [clean_route(r, f"route of sub-swarm {i}", f, t)
               for i, (r, f, t) in enumerate(zip(routes_xy, fly_over, timed))]
    routes_xy, fly_over, timed = [c[0] for c in cleaned], [c[1] for c in cleaned], [c[2] for c in cleaned]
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
    if any(t.any() for t in timed) and not formation.slot_rules:
        raise SwarmInputError("time on target needs rules: slot (the thesis rules have no reference to time)")
    timed_routes = time_routes(formation, routes_xy, fly_over, [subswarm_body(lay, s) for s in range(len(routes_xy))],
                               Timing(timed, timing.at, timing.radius_m) if timing else Timing(timed))
    routes_xy, fly_over, cruise = timed_routes.routes, timed_routes.fly_over, timed_routes.cruise
    turn = math.radians(formation.turnAngle)
    table = np.zeros((len(routes_xy), max(len(r) for r in routes_xy), 3))
    for i, r in enumerate(routes_xy):
        table[i, : len(r), :2] = r
        table[i, : len(r), 2] = m.turn_flags(np.ascontiguousarray(r), turn)
    route_len = np.array([len(r) for r in routes_xy], dtype=np.int64)

    n = int(sum(sizes))
    states = np.zeros((n, m.STATE_SIZE))
    if formation.slot_rules:
        refs, ref_len, conflicts, levels = _slot_start(formation, params, routes_xy, fly_over, cruise, lay,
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
    carried = np.zeros((len(states), m.MAX_NEIGHBOURS, 3))
    gather_positions(states, nb_ids, nb_count, carried)
    return SwarmSetup(formation, params, lay, table, route_len, elevation, states, nb_ids,
                      nb_req, nb_count, carried, refs, ref_len, conflicts, levels, timed_routes)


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


def subswarm_body(lay, s):
    """Designed slot offsets (body frame, m) of sub-swarm s's members."""
    members = np.flatnonzero(lay.subswarm == s)
    return lay.body[members] if len(members) else np.zeros((1, 3))


def _slot_start(formation, params, routes_xy, fly_over, cruise, lay, states, elevation):
    """Slot rules: each sub-swarm flies its reference (reference.sub_swarm_reference) at its
    cruise airspeed; the references start behind the depot along each sub-swarm's first leg,
    so the sub-swarms pass the depot in the sausage's order, each already on its own route.
    Fills the initial states (the UAVs in their slots, flying the slot's velocity, at the set
    altitude over the formation's floor); returns the reference tables and the deconfliction."""
    f = formation
    dt = f.simTimeInterval
    tables, slots, ends = [], [], []
    for s, (route, over) in enumerate(zip(routes_xy, fly_over)):
        members = np.flatnonzero(lay.subswarm == s)
        table, end, fore, lane = sub_swarm_reference(f, route, over, subswarm_body(lay, s), cruise[s])
        ends.append(end)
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


@nb.njit(cache=True, parallel=True)
def oracle_neighbours(states, alive, subswarm, same_subswarm, params):
    """Every UAV's neighbourhood with global knowledge (Kadrovach's model): all live UAVs
    within range are candidates, in ascending id order (a grid of range-sized cells finds
    them without looking at every pair). Used for the initial neighbourhoods, for the offline
    metrics of 5.3.1 and as the batch engine's comparison option."""
    n = states.shape[0]
    ids = np.full((n, m.MAX_NEIGHBOURS), -1, dtype=np.int64)
    req = np.zeros((n, m.MAX_NEIGHBOURS))
    count = np.zeros(n, dtype=np.int64)
    reach = params[m.P_RANGE]
    cell = reach * (1.0 + 1e-9)       # a point within reach is never two cells away
    x0, y0, columns, rows, start, order = cell_index(states[:, m.X], states[:, m.Y], alive, cell)
    chunks = 64
    for c in nb.prange(chunks):
        found = np.empty(n, dtype=np.int64)
        cand_ids = np.empty(n, dtype=np.int64)
        cand_pos = np.empty((n, 3))
        for i in range(c * n // chunks, (c + 1) * n // chunks):
            if not alive[i]:
                continue
            cx = int((states[i, m.X] - x0) / cell)
            cy = int((states[i, m.Y] - y0) / cell)
            f = 0
            for gx in range(max(cx - 1, 0), min(cx + 2, columns)):
                for gy in range(max(cy - 1, 0), min(cy + 2, rows)):
                    k = gx * rows + gy
                    for q in range(start[k], start[k + 1]):
                        found[f] = order[q]
                        f += 1
            near = np.sort(found[:f])
            k = 0
            for j in near:
                if j == i or (same_subswarm and subswarm[j] != subswarm[i]):
                    continue
                dx = states[j, m.X] - states[i, m.X]
                dy = states[j, m.Y] - states[i, m.Y]
                dz = states[j, m.Z] - states[i, m.Z]
                if dx * dx + dy * dy + dz * dz > reach * reach:
                    continue
                cand_ids[k] = j
                cand_pos[k, 0] = states[j, m.X]
                cand_pos[k, 1] = states[j, m.Y]
                cand_pos[k, 2] = states[j, m.Z]
                k += 1
            count[i] = m.select_neighbours(states[i], cand_ids, cand_pos, k, params, ids[i],
                                           req[i])
    return ids, req, count


@nb.njit(cache=True)
def gather_positions(states, nb_ids, nb_count, out):
    """out[i, :nb_count[i]] = the positions of UAV i's neighbours in `states` (the carried
    positions of the states; out is (n, 13, 3))."""
    n = states.shape[0]
    for i in range(n):
        for j in range(nb_count[i]):
            u = nb_ids[i, j]
            out[i, j, 0] = states[u, m.X]
            out[i, j, 1] = states[u, m.Y]
            out[i, j, 2] = states[u, m.Z]
