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

    @property
    def num_uavs(self) -> int:
        return self.states.shape[0]

    @property
    def subswarm(self) -> np.ndarray:
        return self.layout.subswarm

    def route_of(self, uav: int):
        s = self.layout.subswarm[uav]
        return self.routes[s], int(self.route_len[s])


def clean_route(points, where: str) -> np.ndarray:
    """(m, 2) float array of a route without repeated points; at least two waypoints."""
    try:
        xy = np.asarray(points, dtype=float).reshape(-1, 2) if len(points) else np.zeros((0, 2))
    except (TypeError, ValueError) as exc:
        raise SwarmInputError(f"{where}: waypoints must be [x, y] pairs in metres ({exc})") from None
    if not np.all(np.isfinite(xy)):
        raise SwarmInputError(f"{where}: waypoints must be finite numbers")
    keep = np.ones(len(xy), dtype=bool)
    keep[1:] = np.hypot(*(xy[1:] - xy[:-1]).T) > 1e-6
    xy = xy[keep]
    if len(xy) < 2:
        raise SwarmInputError(f"{where}: a route needs at least two distinct waypoints")
    return xy


def build_swarm(formation: Formation, routes_xy, terrain=None, sizes=None) -> SwarmSetup:
    """routes_xy: one waypoint list per sub-swarm, all starting at the depot; terrain: None
    (flat) or (elevation array, Grid); sizes: UAVs per sub-swarm (default percentPath)."""
    formation.validate()
    routes_xy = [clean_route(r, f"route of sub-swarm {i}") for i, r in enumerate(routes_xy)]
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
    lead = routes_xy[0]
    h0 = math.atan2(lead[1, 1] - lead[0, 1], lead[1, 0] - lead[0, 0])
    ch, sh = math.cos(h0), math.sin(h0)
    states = np.zeros((n, m.STATE_SIZE))
    states[:, m.X] = depot[0] + ch * lay.body[:, 0] - sh * lay.body[:, 1]
    states[:, m.Y] = depot[1] + sh * lay.body[:, 0] + ch * lay.body[:, 1]
    for i in range(n):
        states[i, m.Z] = (m.ground(elevation, params, states[i, m.X], states[i, m.Y])
                          + formation.swarmAltitude + lay.layer_z[i])
    states[:, m.HEADING] = h0
    states[:, m.REF_HEADING] = h0
    states[:, m.SPEED] = formation.uavSpeed
    states[:, m.WAYPOINT] = 1
    states[:, m.LANE] = lay.lane
    states[:, m.LAYER_Z] = lay.layer_z
    alive = np.ones(n, dtype=np.bool_)
    nb_ids, nb_req, nb_count = oracle_neighbours(states, alive, lay.subswarm,
                                                 formation.sameSubswarmNeighbours, params)
    carried = gather_positions(states, nb_ids, nb_count)
    return SwarmSetup(formation, params, lay, table, route_len, elevation, states, nb_ids,
                      nb_req, nb_count, carried)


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
