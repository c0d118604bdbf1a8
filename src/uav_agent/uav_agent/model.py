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

from sim_clock import protocol

from . import state_codec
from .airframe import GRAVITY  # m/s^2: a compile-time constant of the kernels

# --- state vector of one UAV -------------------------------------------------------------
X, Y, Z = 0, 1, 2
HEADING = 3           # rad: yaw (thesis kinematics: also the ground track)
CLIMB = 4             # climb (flight-path) angle, rad
SPEED = 5             # horizontal ground speed, m/s
VZ = 6                # vertical speed, m/s
REF_HEADING = 7       # heading at the last synchronised step (sync trigger reference)
WAYPOINT = 8          # index of the next waypoint of the route
TURNS = 9             # number of turn waypoints passed
STATUS = 10           # STATUS_* below
LANE = 11             # lateral offset of this UAV's lane (thesis) / slot (slot rules), m, left +
LAYER_Z = 12          # vertical offset of this UAV's layer from the swarm altitude, metres
EVENTS = 13           # bit set of EVENT_* raised by the last step
BANK = 14             # bank angle, rad, right wing down positive turns right (fixed wing)
AIRSPEED = 15         # true airspeed, m/s (thesis kinematics: the speed itself)
VX = 16               # ground velocity east, m/s
VY = 17               # ground velocity north, m/s
FORE = 18             # fore-aft offset of this UAV's slot from its sub-swarm's reference, m
STATE_SIZE = 19

STATUS_FLYING, STATUS_RETURNING, STATUS_FINISHED = 0.0, 1.0, 2.0
# Step events: the ack flag bits of the tick/ack protocol (sim_clock/protocol.py).
EVENT_HEADING = protocol.FLAG_SYNC_REQUESTED    # heading moved more than syncAngle since sync
EVENT_TURN = protocol.FLAG_WAYPOINT_REACHED     # passed a turn waypoint of the route
EVENT_FINISHED = protocol.FLAG_FINISHED         # passed the last waypoint: remove from the run

# --- step modes (sim_clock/protocol.py, the same numbers as swarm_msgs Tick.MODE_*) ---------
MODE_WARP, MODE_SYNC, MODE_TURN_SYNC = protocol.WARP, protocol.SYNC, protocol.TURN_SYNC

# --- rule sets and flight models (P_RULES, P_FLIGHT) ---------------------------------------
RULES_THESIS, RULES_SLOT = 0.0, 1.0          # r1-r3 of 3.5.2 / designed-slot keeping
FLIGHT_THESIS, FLIGHT_FIXED_WING = 0.0, 1.0  # turn-rate + 10 %/step / bank, airspeed, wind

# --- parameter vector ----------------------------------------------------------------------
P_DT = 0              # step, s
P_SPEED = 1           # cruise speed, m/s (fixed wing: cruise airspeed)
P_MIN_SPEED = 2       # m/s (fixed wing: lowest airspeed flown, above the stall)
P_MAX_SPEED = 3       # m/s (fixed wing: highest airspeed)
P_MAX_SPEED_CHANGE = 4  # thesis kinematics: largest speed change per step, fraction (0.1)
P_MAX_TURN_RATE = 5   # thesis kinematics: rad/s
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
P_RULES = 26          # RULES_*
P_FLIGHT = 27         # FLIGHT_*
P_MAX_ACCEL = 28      # fixed wing: longitudinal acceleration limit, m/s^2
P_MAX_ROLL_RATE = 29  # fixed wing: rad/s
P_MAX_BANK = 30       # fixed wing: rad
P_MAX_FPA = 31        # fixed wing: flight-path angle limit, rad
P_MAX_DESCENT_RATE = 32  # m/s
P_WIND_X = 33         # steady wind (the air's velocity over ground), east, m/s
P_WIND_Y = 34         # north, m/s
P_SLOT_GAIN = 35      # slot rules: velocity command per metre of slot error, 1/s
P_HEADING_GAIN = 36   # slot rules: turn-rate command per radian of heading error, 1/s
P_NB_WEIGHT = 37      # slot rules: share of the neighbours' common slot error followed, [0, 1]
P_SLOT_SPEED = 38     # slot rules: largest correction speed, m/s
P_SEPARATION = 39     # slot rules: a neighbour nearer than this (m) is pushed away from
P_GUSTS = 40          # number of gust modes; then GUST_FIELDS values per mode
GUST_FIELDS = 6       # kx (rad/m), ky, omega (rad/s), phase (rad), amplitude east, north (m/s)
MAX_GUSTS = 8
PARAM_SIZE = P_GUSTS + 1 + GUST_FIELDS * MAX_GUSTS

# --- reference table of a sub-swarm (slot rules), one row per tick -----------------------
R_X, R_Y, R_HEADING, R_SPEED = 0, 1, 2, 3   # m, m, rad (ground track), m/s
R_BAND = 4            # m: altitude band of the deconfliction (0 = the set altitude)
R_FLOOR = 5           # m: the formation's terrain floor (reference.formation_floor)
R_WAYPOINT = 6        # index (in the sub-swarm's route) of the waypoint the reference flies to
REF_SIZE = 7

# Waypoint passage: where the unit vectors of the legs before and after a waypoint sum to
# less than this (a near reversal), the passage plane is normal to the incoming leg instead
# of the bisector.
REVERSAL_SUM = 0.1
# Slot rules: a waypoint the reference left this long ago (s; at the slot's own place along
# the track) counts as passed, however far the UAV in its slot stayed from it. The reference
# may cut a corner by more than the capture radius (a fly-by of several sharp turns, a joint's
# repair loop, homing on a target past the planner's wiggles); the slot follows it and never
# crosses that waypoint's plane, and the UAV would fly the route's end straight on for ever.
# Long enough that the UAV's own passage comes first wherever it flies the corner.
REF_PASSAGE_GRACE_S = 120.0

MAX_NEIGHBOURS = state_codec.MAX_NEIGHBOURS      # table 3.1's 13 (its home: the wire format's bound)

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
def lane_pursuit(own, route, n_route, params):
    """Rule r3 (thesis): unit vector toward the point one look-ahead ahead of this UAV's
    projection on its lane."""
    k = int(own[WAYPOINT])
    ax, ay = route[k - 1, 0], route[k - 1, 1]
    bx, by = route[k, 0], route[k, 1]
    length = math.hypot(bx - ax, by - ay)
    ux, uy = ((bx - ax) / length, (by - ay) / length) if length > 1e-9 else (1.0, 0.0)
    along = (own[X] - ax) * ux + (own[Y] - ay) * uy
    tx, ty = _lane_point(route, n_route, k, own[LANE], along + params[P_LOOKAHEAD])
    gx, gy = tx - own[X], ty - own[Y]
    gnorm = math.hypot(gx, gy)
    if gnorm > 1e-9:
        return gx / gnorm, gy / gnorm
    return math.cos(own[HEADING]), math.sin(own[HEADING])


@nb.njit(cache=True)
def cohesion_separation(own, nb_pos, nb_req, n_nb, params):
    """Rules r1 and r2 (thesis 3.5.2): unit vectors toward (cohesion) or away from
    (separation) each neighbour, weighted by the relative separation error beyond the
    deadband (clipped to 1). Returns the summed pull (x, y, z): r1 acts beyond the threshold
    distance, r2 inside it."""
    cx = cy = cz = 0.0
    band = params[P_DEADBAND]
    for j in range(n_nb):
        dx = nb_pos[j, 0] - own[X]
        dy = nb_pos[j, 1] - own[Y]
        dz = nb_pos[j, 2] - own[Z]
        d = math.sqrt(dx * dx + dy * dy + dz * dz)
        if d < 1e-9:
            continue
        err = (d - nb_req[j]) / nb_req[j]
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
    return cx, cy, cz


@nb.njit(cache=True)
def thesis_commands(own, nb_pos, nb_req, n_nb, mode, route, n_route, params):
    """Rules r1-r3 as the thesis weighs them: (heading command as a direction x, y; speed
    command, m/s; vertical pull, m/s)."""
    gx, gy = lane_pursuit(own, route, n_route, params)
    cx = cy = cz = 0.0
    if mode != MODE_WARP and n_nb > 0:
        cx, cy, cz = cohesion_separation(own, nb_pos, nb_req, n_nb, params)
        wt = params[P_W_TARGET]
    else:
        wt = 1.0
    # Steering takes the mean pull of the neighbours; speed takes their summed pull along
    # the heading, so a UAV that fell behind its forward neighbours catches up.
    sx, sy = cx, cy
    if n_nb > 0:
        cx /= n_nb
        cy /= n_nb
        cz /= n_nb
    return wt * gx + cx, wt * gy + cy, sx, sy, cz * params[P_SPEED]


@nb.njit(cache=True)
def ref_at(ref, tick):
    """Row `tick` of a sub-swarm's reference table (x, y, heading, band + floor); past its
    end, straight on at its speed."""
    last = ref.shape[0] - 1
    k = min(tick, last)
    base = ref[k, R_BAND] + ref[k, R_FLOOR]
    if tick <= last:
        return ref[tick, R_X], ref[tick, R_Y], ref[tick, R_HEADING], base
    h = ref[last, R_HEADING]
    run = (tick - last) * ref[last, R_SPEED]
    return ref[last, R_X] + run * math.cos(h), ref[last, R_Y] + run * math.sin(h), h, base


@nb.njit(cache=True)
def slot_xy(rx, ry, ch, sh, fore, lane):
    """Map (x, y) of the slot (fore, lane) of a formation whose reference point is at (rx, ry)
    heading (cos, sin) = (ch, sh)."""
    return rx + ch * fore - sh * lane, ry + sh * fore + ch * lane


@nb.njit(cache=True)
def neighbour_slots(plan_states, ids, count, subswarm, own_subswarm, out):
    """out[:count] = the slot offsets (fore, lane, layer) the plan gives the UAVs ids[:count];
    a slot is only meaningful in its own sub-swarm's frame: another sub-swarm's fore is NaN
    (slot_commands then only keeps clear of it)."""
    for j in range(count):
        u = ids[j]
        out[j, 0] = plan_states[u, FORE] if subswarm[u] == own_subswarm else np.nan
        out[j, 1] = plan_states[u, LANE]
        out[j, 2] = plan_states[u, LAYER_Z]


@nb.njit(cache=True)
def slot_position(ref, tick, fore, lane):
    """(x, y, base altitude) of the slot (fore, lane) of a rigid formation whose reference
    point flies the table `ref` (the formation turns about a common centre: outer lanes
    faster); the base altitude (terrain floor + band) is the formation's, the same for every
    slot, so the formation keeps its shape in height too."""
    rx, ry, h, base = ref_at(ref, tick)
    x, y = slot_xy(rx, ry, math.cos(h), math.sin(h), fore, lane)
    return x, y, base


@nb.njit(cache=True)
def slot_commands(own, nb_pos, nb_slot, n_nb, mode, ref, tick, params):
    """Slot rules: the ground velocity that takes this UAV to its designed slot, from its
    own route's reference (the plan and the clock) and, in SYNC modes, its neighbours'
    states: each neighbour's position minus its own slot is the formation's displacement
    that neighbour sees; this UAV follows P_NB_WEIGHT of their mean, so the formation keeps
    its shape when a gust pushes it, and neighbours nearer than P_SEPARATION are pushed
    away. Returns (vx, vy) commanded, the slot's turn rate (rad/s), its base altitude (m:
    the formation's terrain floor and band, to which the set altitude and layer are added)."""
    dt = params[P_DT]
    sx0, sy0, _ = slot_position(ref, tick, own[FORE], own[LANE])
    sx1, sy1, base = slot_position(ref, tick + 1, own[FORE], own[LANE])
    _, _, h0, _ = ref_at(ref, tick)
    _, _, h1, _ = ref_at(ref, tick + 1)
    ex, ey = sx0 - own[X], sy0 - own[Y]
    rx = ry = 0.0
    if mode != MODE_WARP and n_nb > 0:
        mx = my = 0.0
        same = 0
        for j in range(n_nb):
            if not math.isnan(nb_slot[j, 0]):     # NaN: another sub-swarm's, another frame
                nx, ny, _ = slot_position(ref, tick, nb_slot[j, 0], nb_slot[j, 1])
                mx += nb_pos[j, 0] - nx
                my += nb_pos[j, 1] - ny
                same += 1
            dx = own[X] - nb_pos[j, 0]
            dy = own[Y] - nb_pos[j, 1]
            dz = own[Z] - nb_pos[j, 2]
            d = math.sqrt(dx * dx + dy * dy + dz * dz)
            if 1e-9 < d < params[P_SEPARATION]:
                push = (params[P_SEPARATION] - d) / d
                rx += push * dx
                ry += push * dy
        if same > 0:
            w = params[P_NB_WEIGHT] / same
            ex += w * mx
            ey += w * my
    gain = params[P_SLOT_GAIN]
    cx, cy = gain * ex + rx, gain * ey + ry
    c = math.hypot(cx, cy)
    if c > params[P_SLOT_SPEED]:
        cx *= params[P_SLOT_SPEED] / c
        cy *= params[P_SLOT_SPEED] / c
    return ((sx1 - sx0) / dt + cx, (sy1 - sy0) / dt + cy, wrap_angle(h1 - h0) / dt, base)


@nb.njit(cache=True)
def wind(params, x, y, t):
    """Wind (velocity of the air over ground, m/s) at (x, y) and time t: the steady vector
    plus seeded gusts, a frozen field of sinusoidal modes (formation.gust_modes)."""
    wx, wy = params[P_WIND_X], params[P_WIND_Y]
    for g in range(int(params[P_GUSTS])):
        o = P_GUSTS + 1 + g * GUST_FIELDS
        s = math.sin(params[o] * x + params[o + 1] * y - params[o + 2] * t + params[o + 3])
        wx += params[o + 4] * s
        wy += params[o + 5] * s
    return wx, wy


@nb.njit(cache=True)
def ground_many(terrain, params, xs, ys):
    """ground() at every (xs[i], ys[i])."""
    out = np.empty(xs.shape[0])
    for i in range(xs.shape[0]):
        out[i] = ground(terrain, params, xs[i], ys[i])
    return out


@nb.njit(cache=True)
def terrain_floor(terrain, params, x, y, ch, sh, speed):
    """Thesis: the highest ground under the next position and just ahead of it."""
    ahead = speed * params[P_TERRAIN_AHEAD]
    return max(ground(terrain, params, x, y),
               ground(terrain, params, x + ch * ahead, y + sh * ahead),
               ground(terrain, params, x + 0.5 * ch * ahead, y + 0.5 * sh * ahead))


TERRAIN_SAMPLES = 16   # ground samples over the terrain horizon (fixed wing, formation floor)
CLIMB_RESERVE = 0.5    # share of the climb limit the terrain profile plans with (the climb law lags)


@nb.njit(cache=True)
def terrain_profile_floor(terrain, params, x, y, vx, vy, climb):
    """Fixed wing: the altitude to hold now so that every point of the ground track in the
    next P_TERRAIN_AHEAD seconds can still be cleared climbing at CLIMB_RESERVE x `climb`
    (m/s); the ground under the UAV itself always counts in full."""
    floor = ground(terrain, params, x, y)
    horizon = params[P_TERRAIN_AHEAD]
    for k in range(1, TERRAIN_SAMPLES + 1):
        t = horizon * k / TERRAIN_SAMPLES
        g = ground(terrain, params, x + vx * t, y + vy * t) - CLIMB_RESERVE * climb * t
        floor = max(floor, g)
    return floor


@nb.njit(cache=True)
def turn_within_limit(heading, hx, hy, params):
    """The thesis' kinematics: heading toward (hx, hy) within the turn-rate limit."""
    if hx * hx + hy * hy > 1e-18:
        turn = wrap_angle(math.atan2(hy, hx) - heading)
        limit = params[P_MAX_TURN_RATE] * params[P_DT]
        turn = min(max(turn, -limit), limit)
        heading = wrap_angle(heading + turn)
    return heading


@nb.njit(cache=True)
def advance_thesis(own, heading, speed_cmd, climb_pull, base, params, terrain, out):
    """The thesis' kinematics after the turn: speed toward speed_cmd (within the speed range)
    at most P_MAX_SPEED_CHANGE a step, straight on along the heading, climb toward the set
    altitude over the highest ground just ahead (slot rules: over the formation's base
    altitude `base`) within the climb-rate limit."""
    dt = params[P_DT]
    speed_cmd = min(max(speed_cmd, params[P_MIN_SPEED]), params[P_MAX_SPEED])
    speed = own[SPEED]
    dv = params[P_MAX_SPEED_CHANGE] * speed
    speed = min(max(speed_cmd, speed - dv), speed + dv)
    ch, sh = math.cos(heading), math.sin(heading)
    nx = own[X] + ch * speed * dt
    ny = own[Y] + sh * speed * dt
    if params[P_RULES] == RULES_SLOT:
        floor = base
    else:
        floor = terrain_floor(terrain, params, nx, ny, ch, sh, speed)
    z_cmd = floor + params[P_ALTITUDE] + own[LAYER_Z]
    vz = (z_cmd - own[Z]) / params[P_CLIMB_TAU] + climb_pull
    vz = min(max(vz, -params[P_MAX_CLIMB_RATE]), params[P_MAX_CLIMB_RATE])
    out[X] = nx
    out[Y] = ny
    out[Z] = own[Z] + vz * dt
    out[HEADING] = heading
    out[SPEED] = speed
    out[AIRSPEED] = speed
    out[VX] = ch * speed
    out[VY] = sh * speed
    out[VZ] = vz
    out[CLIMB] = math.atan2(vz, speed)


@nb.njit(cache=True)
def fly_thesis(own, hx, hy, speed_pull_x, speed_pull_y, climb_pull, params, terrain, out):
    """The thesis' kinematics flying r1-r3: the heading toward (hx, hy), the speed from cruise
    by the formation's pull along the new heading."""
    heading = turn_within_limit(own[HEADING], hx, hy, params)
    along_pull = speed_pull_x * math.cos(heading) + speed_pull_y * math.sin(heading)
    speed_cmd = params[P_SPEED] * (1.0 + params[P_SPEED_GAIN] * along_pull)
    advance_thesis(own, heading, speed_cmd, climb_pull, 0.0, params, terrain, out)


@nb.njit(cache=True)
def fly_thesis_velocity(own, vx, vy, base, params, terrain, out):
    """The thesis' kinematics flying a commanded ground velocity (slot rules without the
    fixed-wing model)."""
    heading = turn_within_limit(own[HEADING], vx, vy, params)
    advance_thesis(own, heading, math.hypot(vx, vy), 0.0, base, params, terrain, out)


@nb.njit(cache=True)
def fly_fixed_wing(own, vx_cmd, vy_cmd, turn_ff, base, tick, params, terrain, out):
    """A fixed-wing point mass in coordinated turns: the commanded ground velocity less the
    wind gives the air velocity to fly; bank follows the turn-rate command within the bank
    limit and the roll-rate limit, the turn rate is g tan(bank) / airspeed; airspeed follows
    its command within the acceleration limit and the envelope; the climb holds the set
    height over the ground profile ahead (slot rules: over the formation's base altitude
    `base`) within the climb, descent and flight-path-angle limits. The ground track is the
    air velocity plus the wind."""
    dt = params[P_DT]
    t = tick * dt
    wx, wy = wind(params, own[X], own[Y], t)
    ax, ay = vx_cmd - wx, vy_cmd - wy
    heading = own[HEADING]
    v = own[AIRSPEED]
    if ax * ax + ay * ay > 1e-18:
        heading_err = wrap_angle(math.atan2(ay, ax) - heading)
    else:
        heading_err = 0.0
    rate_cmd = turn_ff + params[P_HEADING_GAIN] * heading_err
    bank_max = params[P_MAX_BANK]
    bank_cmd = min(max(math.atan(rate_cmd * v / GRAVITY), -bank_max), bank_max)
    roll = params[P_MAX_ROLL_RATE] * dt
    bank = own[BANK] + min(max(bank_cmd - own[BANK], -roll), roll)
    dv = params[P_MAX_ACCEL] * dt
    v_cmd = min(max(math.hypot(ax, ay), params[P_MIN_SPEED]), params[P_MAX_SPEED])
    v_new = v + min(max(v_cmd - v, -dv), dv)
    v_mid = 0.5 * (v + v_new)
    heading_new = wrap_angle(heading + GRAVITY * math.tan(0.5 * (own[BANK] + bank)) / v_mid * dt)
    h_mid = heading + 0.5 * wrap_angle(heading_new - heading)
    # vertical: set height over the ground ahead, within the limits
    gx_est = v_mid * math.cos(h_mid) + wx
    gy_est = v_mid * math.sin(h_mid) + wy
    vz_limit = v_mid * math.sin(params[P_MAX_FPA])
    if params[P_RULES] == RULES_SLOT:
        floor = base
    else:
        floor = terrain_profile_floor(terrain, params, own[X] + gx_est * dt, own[Y] + gy_est * dt,
                                      gx_est, gy_est, min(params[P_MAX_CLIMB_RATE], vz_limit))
    z_cmd = floor + params[P_ALTITUDE] + own[LAYER_Z]
    vz = (z_cmd - own[Z]) / params[P_CLIMB_TAU]
    vz = min(max(vz, -min(params[P_MAX_DESCENT_RATE], vz_limit)),
             min(params[P_MAX_CLIMB_RATE], vz_limit))
    horizontal = math.sqrt(max(v_mid * v_mid - vz * vz, 0.0))
    wx2, wy2 = wind(params, own[X] + gx_est * 0.5 * dt, own[Y] + gy_est * 0.5 * dt, t + 0.5 * dt)
    gvx = horizontal * math.cos(h_mid) + wx2
    gvy = horizontal * math.sin(h_mid) + wy2
    out[X] = own[X] + gvx * dt
    out[Y] = own[Y] + gvy * dt
    out[Z] = own[Z] + vz * dt
    out[HEADING] = heading_new
    out[BANK] = bank
    out[AIRSPEED] = v_new
    out[SPEED] = math.hypot(gvx, gvy)
    out[VX] = gvx
    out[VY] = gvy
    out[VZ] = vz
    out[CLIMB] = math.asin(min(max(vz / v_mid, -1.0), 1.0))


@nb.njit(cache=True)
def pass_waypoints(own, route, n_route, params, out, ref, tick):
    """Waypoint passage: the UAV crossed the bisector plane of the turn at waypoint k (the
    plane normal to the sum of its two leg directions; normal to the incoming leg at the
    last waypoint or where the route reverses, since a UAV that cuts a sharp corner never
    crosses a plane normal to the incoming leg alone), or came within the capture radius of
    it beyond its lane offset (a turn sharper than the UAV can fly would otherwise leave it
    orbiting), or (slot rules) the reference left it REF_PASSAGE_GRACE_S ago. Updates
    WAYPOINT, TURNS and STATUS of `out`; returns the EVENT_* raised."""
    events = 0
    k = int(own[WAYPOINT])
    nx, ny = out[X], out[Y]
    lane = own[LANE]
    left = 0        # slot rules: the waypoints before this one the reference left long ago
    if params[P_RULES] != RULES_THESIS and ref.shape[0] > 1:
        last = ref.shape[0] - 1
        ahead = own[FORE] / (max(ref[min(tick, last), R_SPEED], 1.0) * params[P_DT])
        t = tick + int(round(ahead)) - int(REF_PASSAGE_GRACE_S / params[P_DT])
        if t >= 0:
            left = min(int(ref[min(t, last), R_WAYPOINT]), n_route - 1)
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
                if math.hypot(sx2, sy2) > REVERSAL_SUM:
                    ux, uy = sx2, sy2
        near = math.hypot(nx - bx, ny - by) < params[P_CAPTURE] + abs(lane)
        if k >= left and (nx - bx) * ux + (ny - by) * uy < 0.0 and not near:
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
    return events


@nb.njit(cache=True)
def step(own, nb_pos, nb_req, nb_slot, n_nb, mode, route, n_route, ref, tick, params, terrain,
         out):
    """One simulation step of one UAV from tick `tick`: the rules (P_RULES) turn what the
    UAV knows (its state, its route and reference, its neighbours' positions in SYNC and
    TURN_SYNC modes) into commands, the flight model (P_FLIGHT) flies them, then waypoint
    passage and events. nb_slot holds each neighbour's slot (fore, lane, layer) offsets, ref
    this UAV's sub-swarm reference table (slot rules). Writes the next state into `out`
    (which may not alias `own`)."""
    for i in range(STATE_SIZE):
        out[i] = own[i]
    out[EVENTS] = 0.0
    if own[STATUS] == STATUS_FINISHED:
        return
    if params[P_RULES] == RULES_THESIS:
        hx, hy, pull_x, pull_y, climb_pull = thesis_commands(own, nb_pos, nb_req, n_nb, mode,
                                                             route, n_route, params)
        if params[P_FLIGHT] == FLIGHT_THESIS:
            fly_thesis(own, hx, hy, pull_x, pull_y, climb_pull, params, terrain, out)
        else:
            # r1-r3 give a direction and a speed; the fixed wing flies that ground velocity
            ch, sh = math.cos(own[HEADING]), math.sin(own[HEADING])
            speed = params[P_SPEED] * (1.0 + params[P_SPEED_GAIN] * (pull_x * ch + pull_y * sh))
            norm = math.hypot(hx, hy)
            if norm > 1e-9:
                hx, hy = hx / norm, hy / norm
            fly_fixed_wing(own, speed * hx, speed * hy, 0.0, 0.0, tick, params, terrain, out)
    else:
        vx, vy, turn_ff, base = slot_commands(own, nb_pos, nb_slot, n_nb, mode, ref, tick, params)
        if params[P_FLIGHT] == FLIGHT_THESIS:
            fly_thesis_velocity(own, vx, vy, base, params, terrain, out)
        else:
            fly_fixed_wing(own, vx, vy, turn_ff, base, tick, params, terrain, out)
    events = 0
    if mode != MODE_WARP:
        out[REF_HEADING] = out[HEADING]
    elif abs(wrap_angle(out[HEADING] - own[REF_HEADING])) > params[P_SYNC_ANGLE]:
        events |= EVENT_HEADING
    events |= pass_waypoints(own, route, n_route, params, out, ref, tick)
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
def carry(j, ids, pos, count, carried_ids, carried_count, carried_pos):
    """Put what neighbour j's state carries (its own neighbours' ids[:count] at pos[:count])
    into row j of the 2-hop tables collect_candidates reads."""
    carried_count[j] = count
    for q in range(count):
        carried_ids[j, q] = ids[q]
        carried_pos[j, q, 0] = pos[q, 0]
        carried_pos[j, q, 1] = pos[q, 1]
        carried_pos[j, q, 2] = pos[q, 2]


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
