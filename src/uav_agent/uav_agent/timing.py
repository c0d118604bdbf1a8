"""Time on target (thesis 7.2) for the slot rules, without ROS: the sub-swarms serving the
timed targets get airspeeds within the envelope, and where the slowest is still too early,
a path stretch before the target, so that the first UAV of each passes within the capture
radius of its target at one sim time (the latest of their earliest arrivals) or at a time
the mission sets. Every agent runs this on the same plan, so all agree on the result."""
import math
from dataclasses import dataclass, field

import numpy as np

from . import model as m
from .formation import SwarmInputError
from .reference import sub_swarm_reference
from .targets import TARGET_RADIUS_M

SPEED_BAND = 0.2        # timed sub-swarms fly within +-20 % of uavSpeed (and the envelope)
BISECTIONS = 24
MAX_STRETCH_M = 50000.0


@dataclass(frozen=True)
class Timing:
    """What build_swarm times: per route a flag per waypoint, True at its timed target (at
    most one per route); the arrival time (nan: together) and the capture radius, m."""
    targets: list
    at: float = math.nan
    radius_m: float = TARGET_RADIUS_M


@dataclass
class TimedRoutes:
    routes: list                 # the routes, a stretch waypoint inserted where one is needed
    fly_over: list
    cruise: list                 # airspeed of each sub-swarm's reference, m/s
    goal_s: float = math.nan     # the common arrival time, s (nan: nothing timed)
    planned_s: dict = field(default_factory=dict)     # sub-swarm -> its reference's first arrival, s
    stretch_m: dict = field(default_factory=dict)     # sub-swarm -> lateral offset of its stretch, m


def cruise_range(f):
    """(slowest, fastest) airspeed a timed sub-swarm's reference may fly, m/s: within
    SPEED_BAND of uavSpeed and inside the envelope less the turn margin."""
    low, high = f.airspeed_range()
    margin = f.turn_speed_margin()
    return (max(f.uavSpeed * (1.0 - SPEED_BAND), low + 2.0 * margin),
            min(f.uavSpeed * (1.0 + SPEED_BAND), high - 2.0 * margin))


def first_arrival(table, fore, lane, point, radius, dt):
    """Sim time, s, at which the first slot of the reference comes within `radius` of point
    horizontally (inf if none does)."""
    ch, sh = np.cos(table[:, m.R_HEADING]), np.sin(table[:, m.R_HEADING])
    x = table[:, m.R_X, None] + ch[:, None] * fore[None, :] - sh[:, None] * lane[None, :]
    y = table[:, m.R_Y, None] + sh[:, None] * fore[None, :] + ch[:, None] * lane[None, :]
    inside = np.flatnonzero((np.hypot(x - point[0], y - point[1]) <= radius).any(axis=1))
    return float(inside[0]) * dt if len(inside) else math.inf


def _stretched(route, over, target, offset):
    """The route with a waypoint `offset` m left of the middle of the longest leg before its
    target (offset 0: unchanged)."""
    legs = np.hypot(*np.diff(route[: target + 1], axis=0).T)
    k = int(np.argmax(legs)) + 1                  # leg k-1 -> k
    a, b = route[k - 1], route[k]
    u = (b - a) / legs[k - 1]
    apex = 0.5 * (a + b) + offset * np.array([-u[1], u[0]])
    return np.vstack([route[:k], apex, route[k:]]), np.concatenate([over[:k], [False], over[k:]])


def time_routes(f, routes, fly_over, bodies, timing):
    """TimedRoutes for build_swarm. bodies: per sub-swarm its designed slot offsets."""
    out = TimedRoutes(list(routes), list(fly_over), [f.uavSpeed] * len(routes))
    timed = {s: int(np.flatnonzero(flags)[0]) for s, flags in enumerate(timing.targets) if np.any(flags)}
    if not timed:
        return out
    for s, flags in enumerate(timing.targets):
        if np.count_nonzero(flags) > 1:
            raise SwarmInputError(f"time on target: route {s} has {np.count_nonzero(flags)} timed targets; "
                                  "a sub-swarm can be timed to one")
    dt = f.simTimeInterval
    slow, fast = cruise_range(f)

    point = {s: routes[s][w].copy() for s, w in timed.items()}

    def arrival(s, route, over, cruise):
        table, _, fore, lane = sub_swarm_reference(f, route, over, bodies[s], cruise)
        return first_arrival(table, fore, lane, point[s], timing.radius_m, dt)

    earliest = {s: arrival(s, routes[s], fly_over[s], fast) for s in timed}
    for s, t in earliest.items():
        if not math.isfinite(t):
            raise SwarmInputError(f"time on target: sub-swarm {s} never comes within {timing.radius_m:.0f} m "
                                  "of its timed target")
    goal = max(earliest.values()) if math.isnan(timing.at) else float(timing.at)
    late = {s: t for s, t in earliest.items() if t > goal + dt}
    if late:
        s, t = max(late.items(), key=lambda item: item[1])
        raise SwarmInputError(f"time on target at {goal:.0f} s: sub-swarm {s} cannot arrive before {t:.0f} s "
                              f"(at {fast:.1f} m/s, the fastest its formation may fly)")
    out.goal_s = goal
    for s in timed:
        route, over = routes[s], fly_over[s]
        if arrival(s, route, over, slow) >= goal:
            lo, hi = slow, fast                       # arrival falls as the speed rises
            for _ in range(BISECTIONS):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if arrival(s, route, over, mid) >= goal else (lo, mid)
            out.cruise[s] = lo
        else:
            lo, hi = 0.0, 1000.0                      # metres of stretch: arrival rises with it
            while arrival(s, *_stretched(route, over, timed[s], hi), slow) < goal:
                lo, hi = hi, 2.0 * hi
                if hi > MAX_STRETCH_M:
                    raise SwarmInputError(f"time on target: sub-swarm {s} would need a stretch beyond "
                                          f"{MAX_STRETCH_M / 1000:.0f} km to wait until {goal:.0f} s")
            for _ in range(BISECTIONS):
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if arrival(s, *_stretched(route, over, timed[s], mid), slow) >= goal else (mid, hi)
            out.routes[s], out.fly_over[s] = _stretched(route, over, timed[s], hi)
            out.cruise[s] = slow
            out.stretch_m[s] = hi
        out.planned_s[s] = arrival(s, out.routes[s], out.fly_over[s], out.cruise[s])
    return out
