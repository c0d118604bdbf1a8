"""The swarm behaviour model of one UAV (thesis 3.5.2, 4.3.2), written once in numba.

The agent node calls `step` for its one UAV; the batch engine calls the same `step` for
every UAV inside `step_all`. Inputs are plain arrays so both callers hand it identical
numbers and get identical trajectories.

Frames (REP 103): map is ENU metres; a UAV's body frame is x forward, y left, z up;
heading is the yaw from +x (east), counter-clockwise positive.
"""
import math

import numba as nb
import numpy as np

# --- state vector of one UAV -------------------------------------------------------------
X, Y, Z = 0, 1, 2
HEADING = 3           # rad
CLIMB = 4             # climb angle, rad
SPEED = 5             # horizontal speed, m/s
VZ = 6                # vertical speed, m/s
REF_HEADING = 7       # heading at the last synchronised step (sync trigger reference)
WAYPOINT = 8          # index of the next waypoint of the route
TURNS = 9             # number of turn waypoints passed
STATUS = 10           # STATUS_* below
LANE = 11             # lateral offset of this UAV's lane from the route, metres (left +)
LAYER_Z = 12          # vertical offset of this UAV's layer from the swarm altitude, metres
EVENTS = 13           # bit set of EVENT_* raised by the last step
STATE_SIZE = 14

STATUS_FLYING, STATUS_RETURNING, STATUS_FINISHED = 0.0, 1.0, 2.0
EVENT_HEADING = 1     # heading moved more than syncAngle from the last synchronised heading
EVENT_TURN = 2        # passed a turn waypoint of the route
EVENT_FINISHED = 4    # passed the last waypoint (back at base): remove from the simulation

# --- step modes (the same numbers as swarm_msgs Tick.MODE_*) ------------------------------
MODE_WARP, MODE_SYNC, MODE_TURN_SYNC = 0, 1, 2

# --- parameter vector ----------------------------------------------------------------------
P_DT = 0              # step, s
P_SPEED = 1           # cruise speed, m/s
P_MIN_SPEED = 2
P_MAX_SPEED = 3
P_MAX_SPEED_CHANGE = 4  # largest speed change per step as a fraction of the speed (0.1)
P_MAX_TURN_RATE = 5   # rad/s
P_MAX_CLIMB_RATE = 6  # m/s
P_ALTITUDE = 7        # AGL of the centre layer, m
P_B = 8               # separation b, m
P_W_COHESION = 9
P_W_SEPARATION = 10
P_W_TARGET = 11
P_SYNC_ANGLE = 12     # rad (pi/8)
P_LOOKAHEAD = 13      # lane pursuit look-ahead distance, m
P_RANGE = 14          # neighbour detection range, m
P_SHADOW = 15         # shadow half-angle, rad (30 degrees)
P_TERRAIN = 16        # 1 = follow terrain, 0 = flat ground at 0 m
P_SPEED_GAIN = 17     # speed response to the along-track formation error
P_CLIMB_TAU = 18      # s, time constant of the altitude hold
P_TERRAIN_AHEAD = 19  # s, look-ahead time of the terrain sampling
P_LEVEL_TOL = 20      # a neighbour counts as "level" down to this many b behind
P_X0 = 21             # terrain grid: map x of the south-west corner
P_Y0 = 22
P_CELL = 23           # terrain cell size, m
P_DEADBAND = 24       # relative separation error the rules tolerate
P_CAPTURE = 25        # waypoint capture radius, m (added to the UAV's lane offset)
PARAM_SIZE = 26

MAX_NEIGHBOURS = 13

# The 13 neighbour slots of table 3.1 in the body frame, in units of b:
# co-planar left, right, front (b); front-left, front-right (b/sqrt 2); the plane above
# (b/sqrt 2: left, right, front); the plane below (the same); two levels up and down (b).
SLOT_OFFSETS = np.array([
    (0.0, 1.0, 0.0), (0.0, -1.0, 0.0), (1.0, 0.0, 0.0),
    (0.5, 0.5, 0.0), (0.5, -0.5, 0.0),
    (0.0, 0.5, 0.5), (0.0, -0.5, 0.5), (0.5, 0.0, 0.5),
    (0.0, 0.5, -0.5), (0.0, -0.5, -0.5), (0.5, 0.0, -0.5),
    (0.0, 0.0, 1.0), (0.0, 0.0, -1.0)])
SLOT_DISTANCE = np.sqrt((SLOT_OFFSETS ** 2).sum(axis=1))      # in units of b
SLOT_DIRECTION = SLOT_OFFSETS / SLOT_DISTANCE[:, None]


@nb.njit(cache=True)
def wrap_angle(a):
    """a mapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@nb.njit(cache=True)
def ground(terrain, params, x, y):
    """Terrain elevation under (x, y), bilinear between cell centres, clamped at the edges."""
    if params[P_TERRAIN] == 0.0:
        return 0.0
    rows, cols = terrain.shape
    cell = params[P_CELL]
    c = (x - params[P_X0]) / cell - 0.5
    r = rows - 0.5 - (y - params[P_Y0]) / cell
    c = min(max(c, 0.0), cols - 1.0)
    r = min(max(r, 0.0), rows - 1.0)
    c0 = min(int(c), cols - 2) if cols > 1 else 0
    r0 = min(int(r), rows - 2) if rows > 1 else 0
    fc = c - c0
    fr = r - r0
    c1 = min(c0 + 1, cols - 1)
    r1 = min(r0 + 1, rows - 1)
    top = terrain[r0, c0] * (1.0 - fc) + terrain[r0, c1] * fc
    bottom = terrain[r1, c0] * (1.0 - fc) + terrain[r1, c1] * fc
    return top * (1.0 - fr) + bottom * fr


@nb.njit(cache=True)
def select_neighbours(own, cand_ids, cand_pos, n_cand, params, out_ids, out_req):
    """Kadrovach's neighbourhood (4.3.2): candidates sorted nearest first, each put in the
    nearest of the 13 slots of table 3.1 if that slot is free, it lies level or ahead, within
    range, and outside the 30 degree shadow of a nearer neighbour. Returns the count; fills
    out_ids (ids, nearest first) and out_req (each one's required separation, m)."""
    b = params[P_B]
    ch = math.cos(own[HEADING])
    sh = math.sin(own[HEADING])
    dist = np.empty(n_cand)
    for k in range(n_cand):
        dx = cand_pos[k, 0] - own[X]
        dy = cand_pos[k, 1] - own[Y]
        dz = cand_pos[k, 2] - own[Z]
        dist[k] = math.sqrt(dx * dx + dy * dy + dz * dz)
    order = np.argsort(dist, kind="mergesort")     # stable: ties keep candidate order
    taken = np.zeros(MAX_NEIGHBOURS, dtype=np.bool_)
    dirs = np.empty((MAX_NEIGHBOURS, 3))
    count = 0
    cos_shadow = math.cos(params[P_SHADOW])
    for oi in range(n_cand):
        k = order[oi]
        d = dist[k]
        if d <= 1e-9 or d > params[P_RANGE]:
            continue
        dx = cand_pos[k, 0] - own[X]
        dy = cand_pos[k, 1] - own[Y]
        dz = cand_pos[k, 2] - own[Z]
        forward = (dx * ch + dy * sh) / d
        left = (-dx * sh + dy * ch) / d
        up = dz / d
        if forward * d < -params[P_LEVEL_TOL] * b:
            continue                              # behind: never a neighbour
        shadowed = False
        for j in range(count):
            if forward * dirs[j, 0] + left * dirs[j, 1] + up * dirs[j, 2] > cos_shadow:
                shadowed = True
                break
        if shadowed:
            continue
        best = -1
        best_cos = -2.0
        for s in range(MAX_NEIGHBOURS):
            c = (forward * SLOT_DIRECTION[s, 0] + left * SLOT_DIRECTION[s, 1]
                 + up * SLOT_DIRECTION[s, 2])
            if c > best_cos:
                best_cos = c
                best = s
        if taken[best]:
            continue
        taken[best] = True
        dirs[count, 0] = forward
        dirs[count, 1] = left
        dirs[count, 2] = up
        out_ids[count] = cand_ids[k]
        out_req[count] = SLOT_DISTANCE[best] * b
        count += 1
        if count == MAX_NEIGHBOURS:
            break
    return count


@nb.njit(cache=True)
def _lane_point(route, n_route, k, lane, s):
    """Point at along-track distance s from waypoint k-1 on the lane of leg k-1 -> k,
    continuing onto the following legs when s runs past the leg's end."""
    while True:
        ax, ay = route[k - 1, 0], route[k - 1, 1]
        bx, by = route[k, 0], route[k, 1]
        length = math.hypot(bx - ax, by - ay)
        if length < 1e-9:
            ux, uy = 1.0, 0.0
        else:
            ux, uy = (bx - ax) / length, (by - ay) / length
        if s <= length or k + 1 >= n_route:
            return ax + ux * s - uy * lane, ay + uy * s + ux * lane
        s -= length
        k += 1


@nb.njit(cache=True)
def step(own, nb_pos, nb_req, n_nb, mode, route, n_route, params, terrain, out):
    """One simulation step of one UAV: rules r1 (cohesion) and r2 (separation) from its
    neighbours in SYNC and TURN_SYNC modes, r3 (target seeking: pursuit of its lane along the
    route) always; speed change at most P_MAX_SPEED_CHANGE per step, turn-rate and climb-rate
    limits, terrain following at the set altitude plus its layer offset. Writes the next
    state into `out` (which may not alias `own`)."""
    for i in range(STATE_SIZE):
        out[i] = own[i]
    out[EVENTS] = 0.0
    if own[STATUS] == STATUS_FINISHED:
        return
    dt = params[P_DT]
    px, py, pz = own[X], own[Y], own[Z]
    k = int(own[WAYPOINT])
    lane = own[LANE]

    # r3: pursue the point one look-ahead ahead of this UAV's projection on its lane.
    ax, ay = route[k - 1, 0], route[k - 1, 1]
    bx, by = route[k, 0], route[k, 1]
    length = math.hypot(bx - ax, by - ay)
    ux, uy = ((bx - ax) / length, (by - ay) / length) if length > 1e-9 else (1.0, 0.0)
    along = (px - ax) * ux + (py - ay) * uy
    tx, ty = _lane_point(route, n_route, k, lane, along + params[P_LOOKAHEAD])
    gx, gy = tx - px, ty - py
    gnorm = math.hypot(gx, gy)
    if gnorm > 1e-9:
        gx, gy = gx / gnorm, gy / gnorm
    else:
        gx, gy = math.cos(own[HEADING]), math.sin(own[HEADING])

    # r1 and r2: unit vectors toward (cohesion) or away from (separation) each neighbour,
    # weighted by the relative separation error (clipped to 1), averaged over neighbours.
    cx = cy = cz = 0.0
    if mode != MODE_WARP and n_nb > 0:
        for j in range(n_nb):
            dx = nb_pos[j, 0] - px
            dy = nb_pos[j, 1] - py
            dz = nb_pos[j, 2] - pz
            d = math.sqrt(dx * dx + dy * dy + dz * dz)
            if d < 1e-9:
                continue
            err = (d - nb_req[j]) / nb_req[j]
            # r1 acts beyond the threshold distance, r2 inside it (3.5.2): no pull within
            # the deadband, then growing with the violation, clipped at one.
            band = params[P_DEADBAND]
            if err > band:
                err = min(err - band, 1.0)
            elif err < -band:
                err = max(err + band, -1.0)
            else:
                continue
            w = params[P_W_COHESION] if err > 0.0 else params[P_W_SEPARATION]
            cx += w * err * dx / d
            cy += w * err * dy / d
            cz += w * err * dz / d
        wt = params[P_W_TARGET]
    else:
        wt = 1.0
    # Steering takes the mean pull of the neighbours; speed (below) takes their summed pull
    # along the heading, so a UAV that fell behind its forward neighbours catches up.
    sx, sy = cx, cy
    if n_nb > 0:
        cx /= n_nb
        cy /= n_nb
        cz /= n_nb
    hx = wt * gx + cx
    hy = wt * gy + cy

    # Heading within the turn-rate limit.
    heading = own[HEADING]
    if hx * hx + hy * hy > 1e-18:
        turn = wrap_angle(math.atan2(hy, hx) - heading)
        limit = params[P_MAX_TURN_RATE] * dt
        turn = min(max(turn, -limit), limit)
        heading = wrap_angle(heading + turn)

    # Speed: cruise, faster when the formation pulls ahead, slower when it pulls back.
    ch, sh = math.cos(heading), math.sin(heading)
    along_pull = sx * ch + sy * sh
    speed_cmd = params[P_SPEED] * (1.0 + params[P_SPEED_GAIN] * along_pull)
    speed_cmd = min(max(speed_cmd, params[P_MIN_SPEED]), params[P_MAX_SPEED])
    speed = own[SPEED]
    dv = params[P_MAX_SPEED_CHANGE] * speed
    speed = min(max(speed_cmd, speed - dv), speed + dv)

    # Terrain following: hold the set altitude over the highest ground just ahead.
    nx = px + ch * speed * dt
    ny = py + sh * speed * dt
    ahead = speed * params[P_TERRAIN_AHEAD]
    floor = max(ground(terrain, params, nx, ny),
                ground(terrain, params, nx + ch * ahead, ny + sh * ahead),
                ground(terrain, params, nx + 0.5 * ch * ahead, ny + 0.5 * sh * ahead))
    z_cmd = floor + params[P_ALTITUDE] + own[LAYER_Z]
    vz = (z_cmd - pz) / params[P_CLIMB_TAU] + cz * params[P_SPEED]
    vz = min(max(vz, -params[P_MAX_CLIMB_RATE]), params[P_MAX_CLIMB_RATE])

    out[X] = nx
    out[Y] = ny
    out[Z] = pz + vz * dt
    out[HEADING] = heading
    out[SPEED] = speed
    out[VZ] = vz
    out[CLIMB] = math.atan2(vz, speed)
    events = 0
    if mode != MODE_WARP:
        out[REF_HEADING] = heading
    elif abs(wrap_angle(heading - own[REF_HEADING])) > params[P_SYNC_ANGLE]:
        events |= EVENT_HEADING

    # Waypoint passage: the UAV crossed the bisector plane of the turn at waypoint k (the
    # plane normal to its leg at the last waypoint, or where the route reverses). A plane
    # normal to the incoming leg alone is never crossed by a UAV that cuts a sharp corner),
    # or came within the capture radius of it (beyond its lane offset): a turn sharper than
    # the UAV can fly would otherwise leave it orbiting the waypoint.
    while k < n_route:
        ax, ay = route[k - 1, 0], route[k - 1, 1]
        bx, by = route[k, 0], route[k, 1]
        length = math.hypot(bx - ax, by - ay)
        ux, uy = ((bx - ax) / length, (by - ay) / length) if length > 1e-9 else (1.0, 0.0)
        if k + 1 < n_route:
            cx2, cy2 = route[k + 1, 0] - bx, route[k + 1, 1] - by
            nlen = math.hypot(cx2, cy2)
            if nlen > 1e-9:
                sx2, sy2 = ux + cx2 / nlen, uy + cy2 / nlen
                if math.hypot(sx2, sy2) > 0.1:
                    ux, uy = sx2, sy2
        near = math.hypot(nx - bx, ny - by) < params[P_CAPTURE] + abs(lane)
        if (nx - bx) * ux + (ny - by) * uy < 0.0 and not near:
            break
        if route[k, 2] != 0.0:
            out[TURNS] += 1.0
            events |= EVENT_TURN
        k += 1
    if k >= n_route:
        out[STATUS] = STATUS_FINISHED
        events |= EVENT_FINISHED
        k = n_route - 1
    elif k == n_route - 1:
        out[STATUS] = STATUS_RETURNING
    out[WAYPOINT] = k
    out[EVENTS] = events


@nb.njit(cache=True)
def turn_flags(route_xy, turn_angle):
    """1.0 at interior waypoints where the route turns by more than turn_angle, else 0.0."""
    n = route_xy.shape[0]
    flags = np.zeros(n)
    for k in range(1, n - 1):
        h0 = math.atan2(route_xy[k, 1] - route_xy[k - 1, 1], route_xy[k, 0] - route_xy[k - 1, 0])
        h1 = math.atan2(route_xy[k + 1, 1] - route_xy[k, 1], route_xy[k + 1, 0] - route_xy[k, 0])
        if abs(wrap_angle(h1 - h0)) > turn_angle:
            flags[k] = 1.0
    return flags


@nb.njit(cache=True)
def collect_candidates(own_id, nb_ids, nb_count, nb_pos, carried_ids, carried_count, carried_pos,
                       removed, subswarm, same_subswarm, cand_ids, cand_pos):
    """Neighbour discovery without global knowledge: the candidates are this UAV's current
    neighbours (at the positions their states report) and their neighbours (at the positions
    those states carry), minus removed UAVs, self and, if asked, other sub-swarms. The
    neighbours' carried lists are carried_ids[j, :carried_count[j]] for j < nb_count.
    Fills cand_ids / cand_pos (capacity 13 + 13 * 13) and returns the count."""
    n = 0
    own_sub = subswarm[own_id]
    for j in range(nb_count):
        uid = nb_ids[j]
        if removed[uid] or (same_subswarm and subswarm[uid] != own_sub):
            continue
        cand_ids[n] = uid
        cand_pos[n, 0] = nb_pos[j, 0]
        cand_pos[n, 1] = nb_pos[j, 1]
        cand_pos[n, 2] = nb_pos[j, 2]
        n += 1
    for j in range(nb_count):
        if removed[nb_ids[j]]:
            continue
        for q in range(carried_count[j]):
            uid = carried_ids[j, q]
            if uid == own_id or removed[uid] or (same_subswarm and subswarm[uid] != own_sub):
                continue
            seen = False
            for c in range(n):
                if cand_ids[c] == uid:
                    seen = True
                    break
            if seen:
                continue
            cand_ids[n] = uid
            cand_pos[n, 0] = carried_pos[j, q, 0]
            cand_pos[n, 1] = carried_pos[j, q, 1]
            cand_pos[n, 2] = carried_pos[j, q, 2]
            n += 1
    return n


CANDIDATES = MAX_NEIGHBOURS * (MAX_NEIGHBOURS + 1)


@nb.njit(cache=True)
def neighbourhood(own_id, own, mode, nb_ids, nb_req, nb_count, nb_pos, carried_ids, carried_count,
                  carried_pos, removed, subswarm, same_subswarm, params, out_ids, out_req):
    """The neighbourhood a UAV steps with in a non-warp step. SYNC: determined afresh from the
    current neighbours and their neighbours (collect_candidates + select_neighbours).
    TURN_SYNC: fixed, only removed UAVs dropped. Returns the count (ids in out_ids)."""
    if mode == MODE_SYNC:
        cand_ids = np.empty(CANDIDATES, dtype=np.int64)
        cand_pos = np.empty((CANDIDATES, 3))
        n = collect_candidates(own_id, nb_ids, nb_count, nb_pos, carried_ids, carried_count,
                               carried_pos, removed, subswarm, same_subswarm, cand_ids, cand_pos)
        return select_neighbours(own, cand_ids, cand_pos, n, params, out_ids, out_req)
    count = 0
    for j in range(nb_count):
        if not removed[nb_ids[j]]:
            out_ids[count] = nb_ids[j]
            out_req[count] = nb_req[j]
            count += 1
    return count
