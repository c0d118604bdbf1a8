"""What the slot rules derive from the plan, once, before the flight (no ROS): every agent and
the batch engine compute the same tables from the same routes, so this is plan knowledge,
not global knowledge of the swarm's state.

- The reference of each sub-swarm: where the centre of its rigid formation is at every tick.
  A virtual lead vehicle flies the route with the formation's turn limits: curvature at
  most `kappa_max` (so the outer lanes, faster in the turn, stay inside the airspeed
  envelope and the bank limit) and curvature changing at most `kappa_rate` per metre (so
  no lane is asked for more than half the acceleration limit). It flies round the corners
  of gentle turns (the turn starts early enough for the widest lane) and over the waypoint
  of sharp ones (a target at a joint is overflown, then the route is rejoined).
- Its ground speed keeps the centre's airspeed at cruise in the steady wind.
- The formation's terrain floor: at every tick the highest ground under any of its slots
  over the next terrainHorizon seconds of the reference, less what half the climb limit
  gains by then. Every UAV holds the set altitude plus its layer over that one floor, so the
  formation keeps its shape in height and starts a climb early enough for its widest lane.
- Deconfliction by the plan: sub-swarms whose designed slots would come closer than
  `CONFLICT_B` x b at the same tick (the start behind the depot, the way home, crossing
  routes) fly those stretches in different altitude bands, entered and left at a gentle
  climb rate; the lead sub-swarm keeps its altitude.
"""
import math

import numba as nb
import numpy as np

from . import model as m
from .airframe import GRAVITY
from .grid_index import cell_index

CONFLICT_B = 0.65     # slots of two sub-swarms nearer than this (in b) at one tick conflict
SUBSTEPS = 4          # integration steps of the lead vehicle per simulation step


def turn_limits(fore, lane, cruise, v_low, v_high, max_bank, max_accel):
    """(kappa_max 1/m, kappa_rate 1/m^2) for a rigid formation with these slot offsets (m):
    at curvature kappa a slot (f, l) moves at cruise * |(1 - l kappa, f kappa)|, which must
    stay within [v_low, v_high]; its bank for the turn rate cruise * kappa must stay within
    70 % of max_bank; a change of curvature must not ask more than half max_accel of any slot."""
    fore = np.asarray(fore, dtype=float)
    lane = np.asarray(lane, dtype=float)

    def fits(kappa):
        speed = cruise * np.hypot(1.0 - lane * kappa, fore * kappa)
        bank = np.arctan(cruise * kappa * speed / GRAVITY)
        return (speed.max() <= v_high and speed.min() >= v_low
                and bank.max() <= 0.7 * max_bank)

    low, high = 0.0, 1.0 / 20.0
    if fits(high):
        low = high
    for _ in range(60):
        mid = 0.5 * (low + high)
        if fits(mid):
            low = mid
        else:
            high = mid
    kappa_max = max(low, 1.0 / 20000.0)
    extent = max(float(np.hypot(fore, lane).max()), 1.0)
    kappa_rate = 0.5 * max_accel / (cruise * cruise * extent)
    return kappa_max, kappa_rate


def gust_modes(amplitude, length, seed, wind_xy, count=m.MAX_GUSTS):
    """(count, 6) gust modes: wave vectors of wavelengths length/2 .. 2 length in seeded
    directions, advected by the steady wind, amplitudes giving `amplitude` m/s RMS per axis."""
    if amplitude <= 0.0:
        return np.zeros((0, m.GUST_FIELDS))
    rng = np.random.default_rng(seed)
    modes = np.zeros((count, m.GUST_FIELDS))
    for g in range(count):
        wavelength = length * 2.0 ** rng.uniform(-1.0, 1.0)
        k = 2.0 * math.pi / wavelength
        bearing = rng.uniform(0.0, 2.0 * math.pi)
        kx, ky = k * math.cos(bearing), k * math.sin(bearing)
        # frozen field carried by the mean wind, plus a slow evolution of its own
        omega = kx * wind_xy[0] + ky * wind_xy[1] + rng.uniform(0.02, 0.1)
        direction = rng.uniform(0.0, 2.0 * math.pi)
        a = amplitude * math.sqrt(2.0 / count) * math.sqrt(2.0)
        modes[g] = (kx, ky, omega, rng.uniform(0.0, 2.0 * math.pi),
                    a * math.cos(direction), a * math.sin(direction))
    return modes


@nb.njit(cache=True)
def _ground_speed(heading, airspeed, wind_x, wind_y):
    """Ground speed along `heading` at which the airspeed is `airspeed` in a steady wind."""
    dx, dy = math.cos(heading), math.sin(heading)
    along = wind_x * dx + wind_y * dy
    cross = wind_x * dy - wind_y * dx
    return along + math.sqrt(max(airspeed * airspeed - cross * cross, 1.0))


@nb.njit(cache=True)
def _switch_distances(points, fly_over, flyby_limit, kappa_max, kappa_rate):
    """Distance before each waypoint at which the lead vehicle turns onto the next leg:
    round the corner (tangent length of the turn with its curvature ramps) where the route
    turns by at most flyby_limit, over the waypoint (0) where it turns more or where
    fly_over says so (a target)."""
    n = points.shape[0]
    out = np.zeros(n)
    radius = 1.0 / kappa_max
    ramp = kappa_max / kappa_rate
    for k in range(1, n - 1):
        h0 = math.atan2(points[k, 1] - points[k - 1, 1], points[k, 0] - points[k - 1, 0])
        h1 = math.atan2(points[k + 1, 1] - points[k, 1], points[k + 1, 0] - points[k, 0])
        turn = abs(m.wrap_angle(h1 - h0))
        if turn > flyby_limit or fly_over[k]:
            continue
        if turn * radius < ramp:          # the ramps alone make the turn
            tangent = math.sqrt(turn / kappa_rate)
        else:
            tangent = radius * math.tan(0.5 * turn) + 0.5 * ramp
        before = math.hypot(points[k, 0] - points[k - 1, 0], points[k, 1] - points[k - 1, 1])
        after = math.hypot(points[k + 1, 0] - points[k, 0], points[k + 1, 1] - points[k, 1])
        out[k] = min(tangent, 0.5 * before, 0.5 * after)
    return out


@nb.njit(cache=True)
def _leg(points, k):
    """Leg k-1 -> k of the polyline: its start, end and unit direction."""
    ax, ay = points[k - 1, 0], points[k - 1, 1]
    bx, by = points[k, 0], points[k, 1]
    length = max(math.hypot(bx - ax, by - ay), 1e-9)
    return ax, ay, bx, by, (bx - ax) / length, (by - ay) / length


HOME_TURN_RADII = 3.0     # the lead vehicle homes on a target from this many turn radii


@nb.njit(cache=True)
def _passed(x, y, heading, bx, by, ux, uy, switch, over):
    """Whether the lead vehicle at (x, y) is done with waypoint b: a target once it lies
    behind the vehicle's own heading (the closest pass of its homing), any other waypoint
    once the vehicle is within `switch` of it along the leg."""
    if over:
        return (bx - x) * math.cos(heading) + (by - y) * math.sin(heading) <= 0.0
    return (bx - x) * ux + (by - y) * uy <= switch


@nb.njit(cache=True)
def fly_reference(points, fly_over, flyby_limit, kappa_max, kappa_rate, airspeed, wind_x, wind_y, dt,
                  beyond_m, max_ticks, heading0=math.nan):
    """The reference table (ticks, REF_SIZE) of a lead vehicle flying the polyline `points`
    from its first point, with line-of-sight guidance onto each leg, curvature within
    kappa_max and its change within kappa_rate; it ends beyond_m past the last point. It
    passes over the waypoints flagged in fly_over (bool per point). It starts heading
    towards the second point, or along heading0 (rad) when given (a revised route starts
    where the reference flies, with the heading it has there)."""
    n = points.shape[0]
    switch = _switch_distances(points, fly_over, flyby_limit, kappa_max, kappa_rate)
    out = np.zeros((max_ticks, m.REF_SIZE))
    x, y = points[0, 0], points[0, 1]
    heading = math.atan2(points[1, 1] - y, points[1, 0] - x) if math.isnan(heading0) else heading0
    kappa = 0.0
    k = 1
    lookahead = 1.5 / kappa_max
    home_radius = HOME_TURN_RADII / kappa_max
    next_target = np.full(n, -1)
    for i in range(n - 1, 0, -1):
        next_target[i] = i if fly_over[i] else (next_target[i + 1] if i + 1 < n else -1)
    gain = 4.0 / lookahead
    h = dt / SUBSTEPS
    last_leg = max_ticks
    for tick in range(max_ticks):
        v = _ground_speed(heading, airspeed, wind_x, wind_y)
        out[tick, m.R_X] = x
        out[tick, m.R_Y] = y
        out[tick, m.R_HEADING] = heading
        out[tick, m.R_SPEED] = v
        out[tick, m.R_WAYPOINT] = k
        for _ in range(SUBSTEPS):
            ax, ay, bx, by, ux, uy = _leg(points, k)
            while k < n - 1 and _passed(x, y, heading, bx, by, ux, uy, switch[k], fly_over[k]):
                k += 1
                ax, ay, bx, by, ux, uy = _leg(points, k)
            # the planner's path wiggles at its cells' scale, far below the formation's turn
            # radius: near the next target, home on it straight past the waypoints between
            j = next_target[k]
            if j > k and math.hypot(points[j, 0] - x, points[j, 1] - y) <= home_radius:
                k = j
                ax, ay, bx, by, ux, uy = _leg(points, k)
            if k == n - 1:
                last_leg = min(last_leg, tick)
                if (x - bx) * ux + (y - by) * uy > beyond_m:
                    return out[:tick + 1], last_leg
            if fly_over[k]:
                wanted = math.atan2(by - y, bx - x)         # home on a target: pass over it
            else:
                cross = -(x - ax) * uy + (y - ay) * ux      # left of the leg, m
                wanted = math.atan2(uy, ux) - math.atan(cross / lookahead)
            kappa_cmd = min(max(gain * m.wrap_angle(wanted - heading), -kappa_max), kappa_max)
            dk = kappa_rate * v * h
            kappa += min(max(kappa_cmd - kappa, -dk), dk)
            mid = heading + 0.5 * kappa * v * h
            x += v * math.cos(mid) * h
            y += v * math.sin(mid) * h
            heading = m.wrap_angle(heading + kappa * v * h)
            v = _ground_speed(heading, airspeed, wind_x, wind_y)
    return out, last_leg


def _conflict_ticks(ref_a, fore_a, lane_a, end_a, ref_b, fore_b, lane_b, end_b, radius_a,
                    radius_b, limit):
    """Ticks at which a slot of sub-swarm a and one of b are nearer than `limit` (m),
    horizontally (so that no altitude of either, bands and their ramps included, can bring
    them nearer), while both still fly (before their end ticks). The larger sub-swarm's
    slots are put in a grid in its own frame (rigid: one grid for every tick), and each slot
    of the smaller one is tested against the slots of the 3 x 3 cells about it."""
    if len(fore_a) < len(fore_b):
        ref_a, fore_a, lane_a, ref_b, fore_b, lane_b = ref_b, fore_b, lane_b, ref_a, fore_a, lane_a
    return _conflict_ticks_grid(ref_a, fore_a, lane_a, ref_b, fore_b, lane_b, min(end_a, end_b),
                                radius_a + radius_b, limit)


@nb.njit(cache=True)
def _conflict_ticks_grid(ref_a, fore_a, lane_a, ref_b, fore_b, lane_b, ticks, radii, limit):
    out = np.zeros(max(ticks, 0), dtype=np.bool_)
    limit2 = limit * limit
    cell = limit * (1.0 + 1e-6)        # a slot within `limit` is never two cells away
    alive = np.ones(fore_a.shape[0], dtype=np.bool_)
    f0, l0, columns, rows, start, order = cell_index(fore_a, lane_a, alive, cell)
    for t in range(ticks):
        dx = ref_a[t, m.R_X] - ref_b[t, m.R_X]
        dy = ref_a[t, m.R_Y] - ref_b[t, m.R_Y]
        if math.hypot(dx, dy) > radii + limit:
            continue
        ca, sa = math.cos(ref_a[t, m.R_HEADING]), math.sin(ref_a[t, m.R_HEADING])
        cb, sb = math.cos(ref_b[t, m.R_HEADING]), math.sin(ref_b[t, m.R_HEADING])
        found = False
        for j in range(fore_b.shape[0]):
            xb, yb = m.slot_xy(ref_b[t, m.R_X], ref_b[t, m.R_Y], cb, sb, fore_b[j], lane_b[j])
            ex, ey = xb - ref_a[t, m.R_X], yb - ref_a[t, m.R_Y]
            cf = math.floor((ca * ex + sa * ey - f0) / cell)      # b's slot in a's frame
            cl = math.floor((-sa * ex + ca * ey - l0) / cell)
            if cf < -1 or cf > columns or cl < -1 or cl > rows:
                continue
            for gf in range(max(cf - 1, 0), min(cf + 2, columns)):
                for gl in range(max(cl - 1, 0), min(cl + 2, rows)):
                    k = gf * rows + gl
                    for q in range(start[k], start[k + 1]):
                        i = order[q]
                        xa, ya = m.slot_xy(ref_a[t, m.R_X], ref_a[t, m.R_Y], ca, sa, fore_a[i],
                                           lane_a[i])
                        if (xa - xb) ** 2 + (ya - yb) ** 2 < limit2:
                            found = True
                            break
                    if found:
                        break
                if found:
                    break
            if found:
                break
        out[t] = found
    return out


FLOOR_SLOTS = 400     # the floor samples at most this many slots of a sub-swarm


@nb.njit(cache=True)
def formation_floor(ref, fore, lane, terrain, params, horizon, climb):
    """Fill ref[:, R_FLOOR]: for each tick the highest ground under a slot of the formation
    at that tick or later within `horizon` seconds, less CLIMB_RESERVE x climb (m/s) x the
    time until then. The highest ground under the slots is found once per tick (the max
    commutes with subtracting the lift, exactly in floating point too)."""
    dt = params[m.P_DT]
    stride = max(1, fore.shape[0] // FLOOR_SLOTS)
    samples = m.TERRAIN_SAMPLES + 1
    offset = np.empty(samples, dtype=np.int64)
    lift = np.empty(samples)
    for k in range(samples):
        ahead = horizon * k / m.TERRAIN_SAMPLES
        offset[k] = int(ahead / dt + 0.5)
        lift[k] = m.CLIMB_RESERVE * climb * ahead
    highest = np.empty(ref.shape[0] + offset.max())
    for t in range(highest.shape[0]):
        rx, ry, h, _ = m.ref_at(ref, t)
        ch, sh = math.cos(h), math.sin(h)
        top = -1e300
        for i in range(0, fore.shape[0], stride):
            x, y = m.slot_xy(rx, ry, ch, sh, fore[i], lane[i])
            top = max(top, m.ground(terrain, params, x, y))
        highest[t] = top
    for t in range(ref.shape[0]):
        floor = -1e300
        for k in range(samples):
            floor = max(floor, highest[t + offset[k]] - lift[k])
        ref[t, m.R_FLOOR] = floor


def centred_slots(body):
    """(fore, lane, centre) of a sub-swarm's designed slots about the centre row it turns
    about: fore-aft offsets from the middle of the sub-swarm, lateral ones as the lattice has
    them, and that middle's offset in the body frame (m)."""
    centre = 0.5 * (body[:, 0].max() + body[:, 0].min())
    return body[:, 0] - centre, body[:, 1].copy(), centre


def formation_turn_limits(f, fore, lane, cruise):
    """(kappa_max, kappa_rate) of Formation f's rigid sub-swarm with these centred slots at
    airspeed `cruise`: turn_limits within the airspeed envelope less the turn margin."""
    low, high = f.airspeed_range()
    margin = f.turn_speed_margin()
    return turn_limits(fore, lane, cruise, low + margin, high - margin, math.radians(f.maxBank), f.maxAccel)


def turn_radius_m(f, body, cruise):
    """The turn radius (m) of a sub-swarm of Formation f with designed slots `body` at airspeed `cruise`."""
    fore, lane, _ = centred_slots(body)
    return 1.0 / formation_turn_limits(f, fore, lane, cruise)[0]


def sub_swarm_reference(f, route, fly_over, body, cruise, heading0=None):
    """The reference of one sub-swarm (slot rules): (table, end tick, fore, lane). Its
    designed slots are its sausage rows about their centre, and the formation turns about
    that centre row on the route: fore-aft offsets from the middle of the sub-swarm, lateral
    ones as the lattice has them (the sub-swarms' lattices keep meshing where they fly one
    after another). The reference starts as far behind the depot, along the first leg, as
    the centre lies behind the lead row, and flies at airspeed `cruise` (m/s) with the turn
    limits of the rigid formation at that speed. f: the Formation. With heading0 (rad; a
    revised route from where the reference flies) it starts at the route's first point with
    that heading, not behind the depot."""
    dt = f.simTimeInterval
    fore, lane, centre = centred_slots(body)
    kappa_max, kappa_rate = formation_turn_limits(f, fore, lane, cruise)
    first = route[1] - route[0]
    first = first / np.hypot(*first)
    behind = max(-centre, 0.0) if heading0 is None else 0.0
    points = route if behind < 1.0 else np.vstack([route[0] - behind * first, route])
    over = fly_over if behind < 1.0 else np.concatenate([[False], fly_over])
    length = float(np.hypot(*np.diff(points, axis=0).T).sum())
    beyond = float(fore.max() - fore.min()) + 2000.0
    max_ticks = int((length + beyond) / (0.5 * cruise) / dt) + 10
    table, last_leg = fly_reference(np.ascontiguousarray(points), np.ascontiguousarray(over, dtype=np.bool_),
                                    math.radians(f.flyOverAngle), kappa_max, kappa_rate, cruise, f.windEast,
                                    f.windNorth, dt, beyond, max_ticks,
                                    math.nan if heading0 is None else float(heading0))
    if len(points) > len(route):
        table[:, m.R_WAYPOINT] -= 1                  # waypoints of `route`, not of `points`
    last = route[-1] - route[-2]
    return table, end_tick(table, last_leg, route[-1], last / np.hypot(*last), fore), fore, lane


def end_tick(ref, last_leg, end_xy, last_dir, fore):
    """First tick (on the last leg) at which every slot of the sub-swarm has passed the
    route's end plane."""
    along = (ref[:, m.R_X] - end_xy[0]) * last_dir[0] + (ref[:, m.R_Y] - end_xy[1]) * last_dir[1]
    past = np.flatnonzero(along[last_leg:] > -float(np.min(fore)) + 1.0)
    return int(past[0]) + last_leg if len(past) else len(ref)


def deconflict(refs, slots, ends, b, band_height, ramp_rate, dt):
    """Altitude bands (written into each reference's R_BAND column) for sub-swarms whose
    slots would meet: greedy levels over the conflict graph (sub-swarm 0 stays at level 0),
    each band flown only around its conflicts, entered and left at ramp_rate (m/s).
    refs: list of tables; slots: list of (fore, lane) arrays; ends: list of end ticks.
    Returns ([(sub-swarm a, sub-swarm b, conflicting ticks)], level of each sub-swarm,
    [(a, b, ticks the pair must share one terrain floor: its conflicts and their ramps)])."""
    count = len(refs)
    radius = [float(np.hypot(fore, lane).max()) if len(fore) else 0.0 for fore, lane in slots]
    conflict = [np.zeros(len(r), dtype=bool) for r in refs]
    ramp_ticks = band_height / (ramp_rate * dt)
    edges, windows = [], []
    for a in range(count):
        for c in range(a + 1, count):
            if not len(slots[a][0]) or not len(slots[c][0]):
                continue
            hits = _conflict_ticks(refs[a], *slots[a], ends[a], refs[c], *slots[c], ends[c],
                                   radius[a], radius[c], CONFLICT_B * b)
            if hits.any():
                edges.append((a, c, int(hits.sum())))
                windows.append((a, c, _ticks_to(hits) <= ramp_ticks + 1))
                conflict[a][: len(hits)] |= hits
                conflict[c][: len(hits)] |= hits
    level = [0] * count
    for s in range(1, count):          # edges have a < c: the levels of s's earlier partners
        taken = {level[a] for a, c, _ in edges if c == s}
        level[s] = next(v for v in range(count + 1) if v not in taken)
    for s, ref in enumerate(refs):
        if level[s] == 0 or not conflict[s].any():
            continue
        shape = np.clip(1.0 - (_ticks_to(conflict[s]) - 1) / ramp_ticks, 0.0, 1.0)
        ref[:, m.R_BAND] = level[s] * band_height * (0.5 - 0.5 * np.cos(math.pi * shape))
    return edges, level, windows


def _ticks_to(mask):
    """For every tick of `mask`, the number of ticks to the nearest True one."""
    hit = np.flatnonzero(mask)
    t = np.arange(len(mask))
    pos = np.searchsorted(hit, t)
    before = np.abs(t - hit[np.clip(pos - 1, 0, len(hit) - 1)])
    after = np.abs(hit[np.clip(pos, 0, len(hit) - 1)] - t)
    return np.minimum(before, after)


def share_floors(refs, windows):
    """Two sub-swarms in different bands are only apart in height if they fly over the same
    floor: over each conflict and its ramps, both take the higher of their two floors."""
    for a, c, window in windows:
        n = len(window)
        common = np.maximum(refs[a][:n, m.R_FLOOR], refs[c][:n, m.R_FLOOR])
        refs[a][:n, m.R_FLOOR] = np.where(window, common, refs[a][:n, m.R_FLOOR])
        refs[c][:n, m.R_FLOOR] = np.where(window, common, refs[c][:n, m.R_FLOOR])
