"""Swarm metrics of 5.3.1, computed offline from recorded states (the batch engine's Track or
a bag's UavState messages): at each tick every live UAV's neighbourhood is determined as in
the thesis (table 3.1 slots, nearest first, shadowing, with global knowledge of the
recording), then

- neighbourhood size (eq. 5.1: mean over the live UAVs);
- threshold violations: neighbours whose distance differs from the slot's required
  separation by more than 20 % of it (fraction of all neighbour pairs);
- violation magnitude (eq. 5.2): per UAV the mean |distance - required| over its
  neighbours, metres, averaged over the UAVs;
- fan-out: RMS horizontal distance of each sub-swarm's members from its centroid, metres;
- arrival times: first tick each UAV passed each turn waypoint and when it finished.
"""
import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from . import model as m
from .swarm import oracle_neighbours
from .targets import horizontal_miss

THRESHOLD = 0.2


def closest_passes(position, alive, subswarm, targets):
    """For each target (sub-swarm, x, y), the closest horizontal pass of any live UAV of the
    sub-swarm that serves it, metres (inf if none lived): swarm_bringup.outcome's rule, on a
    whole recorded track (position (T, n, >= 2), alive (T, n)) at once."""
    out = []
    for route, tx, ty in targets:
        members = subswarm == route
        d = horizontal_miss(position[:, members, 0], position[:, members, 1], tx, ty)
        out.append(float(np.where(alive[:, members], d, np.inf).min(initial=np.inf)))
    return out


@nb.njit(cache=True)
def _errors(states, ids, req, count):
    """Per UAV: (violating neighbours, mean |d - req| over its neighbours)."""
    n = states.shape[0]
    violations = np.zeros(n, dtype=np.int64)
    magnitude = np.zeros(n)
    for i in range(n):
        total = 0.0
        for j in range(count[i]):
            u = ids[i, j]
            dx = states[u, m.X] - states[i, m.X]
            dy = states[u, m.Y] - states[i, m.Y]
            dz = states[u, m.Z] - states[i, m.Z]
            err = abs(np.sqrt(dx * dx + dy * dy + dz * dz) - req[i, j])
            total += err
            if err > THRESHOLD * req[i, j]:
                violations[i] += 1
        if count[i] > 0:
            magnitude[i] = total / count[i]
    return violations, magnitude


@dataclass
class SwarmMetrics:
    time_s: np.ndarray              # (T,)
    neighbourhood_size: np.ndarray  # (T,) mean over live UAVs
    violation_fraction: np.ndarray  # (T,) violating pairs / all pairs
    violation_magnitude: np.ndarray # (T,) mean over live UAVs with neighbours, metres
    small_violation_fraction: np.ndarray   # (T,) the same over sub-swarms other than the largest
    fan_out: np.ndarray             # (T, sub-swarms) RMS distance from the centroid, metres
    live: np.ndarray                # (T,) live UAVs

    def at(self, seconds: float) -> dict:
        k = int(np.argmin(np.abs(self.time_s - seconds)))
        return dict(t_s=float(self.time_s[k]),
                    neighbourhood_size=float(self.neighbourhood_size[k]),
                    violation_fraction=float(self.violation_fraction[k]),
                    violation_magnitude_m=float(self.violation_magnitude[k]))

    def summary(self) -> dict:
        return dict(mean_neighbourhood_size=float(np.mean(self.neighbourhood_size)),
                    mean_violation_fraction=float(np.mean(self.violation_fraction)),
                    mean_violation_magnitude_m=float(np.mean(self.violation_magnitude)),
                    at_0=self.at(0.0), at_50=self.at(50.0), at_end=self.at(self.time_s[-1]))


def swarm_metrics(ticks, position, heading, alive, subswarm, params, step_s,
                  same_subswarm=True) -> SwarmMetrics:
    """ticks (T,), position (T, n, 3), heading (T, n), alive (T, n), subswarm (n,)."""
    subswarm = np.asarray(subswarm, dtype=np.int64)
    groups = np.unique(subswarm)
    largest = groups[np.argmax([np.sum(subswarm == g) for g in groups])]
    rows = len(ticks)
    out = {k: np.zeros(rows) for k in ("size", "frac", "mag", "small", "live")}
    fan = np.zeros((rows, len(groups)))
    states = np.zeros((position.shape[1], m.STATE_SIZE))
    for t in range(rows):
        live = np.ascontiguousarray(alive[t])
        states[:, :3] = position[t]
        states[:, m.HEADING] = heading[t]
        ids, req, count = oracle_neighbours(states, live, subswarm, same_subswarm, params)
        violations, magnitude = _errors(states, ids, req, count)
        n_live = max(int(live.sum()), 1)
        out["live"][t] = live.sum()
        out["size"][t] = count[live].sum() / n_live
        pairs = count[live].sum()
        out["frac"][t] = violations[live].sum() / pairs if pairs else 0.0
        has = live & (count > 0)
        out["mag"][t] = magnitude[has].mean() if has.any() else 0.0
        small = live & (subswarm != largest)
        small_pairs = count[small].sum()
        out["small"][t] = violations[small].sum() / small_pairs if small_pairs else 0.0
        for gi, g in enumerate(groups):
            members = live & (subswarm == g)
            if members.any():
                xy = position[t, members, :2]
                fan[t, gi] = float(np.sqrt(((xy - xy.mean(axis=0)) ** 2).sum(axis=1).mean()))
    return SwarmMetrics(np.asarray(ticks, dtype=float) * step_s, out["size"], out["frac"],
                        out["mag"], out["small"], fan, out["live"])


# --- formation measures beyond the thesis (Vasarhelyi et al., Science Robotics 2018) -------
NEAR_MISS_B = 0.5     # a pair closer than this (in b) is a near miss


@nb.njit(cache=True)
def _pair_measures(position, alive, subswarm, b, link, near, near_within, near_between):
    """At one tick: the nearest pair within a sub-swarm and between sub-swarms (m), near
    misses recorded in the (n, n) matrices, and each UAV's cluster root (links within
    `link` metres, union-find within its sub-swarm)."""
    n = position.shape[0]
    parent = np.arange(n)
    best_within = np.inf
    best_between = np.inf
    for i in range(n):
        if not alive[i]:
            continue
        for j in range(i + 1, n):
            if not alive[j]:
                continue
            dx = position[i, 0] - position[j, 0]
            dy = position[i, 1] - position[j, 1]
            dz = position[i, 2] - position[j, 2]
            d = math.sqrt(dx * dx + dy * dy + dz * dz)
            if subswarm[i] == subswarm[j]:
                best_within = min(best_within, d)
                if d < near:
                    near_within[i, j] = True
                if d <= link:
                    ri = i
                    while parent[ri] != ri:
                        ri = parent[ri]
                    rj = j
                    while parent[rj] != rj:
                        rj = parent[rj]
                    if ri != rj:
                        parent[max(ri, rj)] = min(ri, rj)
            else:
                best_between = min(best_between, d)
                if d < near:
                    near_between[i, j] = True
    for i in range(n):
        r = i
        while parent[r] != r:
            r = parent[r]
        parent[i] = r
    return best_within, best_between, parent


def _procrustes_error(points, design):
    """Horizontal distance of each point from its designed slot after the best rigid fit
    (rotation + translation) of the design onto the points."""
    p = points - points.mean(axis=0)
    q = design - design.mean(axis=0)
    angle = math.atan2(float((q[:, 0] * p[:, 1] - q[:, 1] * p[:, 0]).sum()),
                       float((q[:, 0] * p[:, 0] + q[:, 1] * p[:, 1]).sum()))
    c, s = math.cos(angle), math.sin(angle)
    fitted = np.column_stack([c * q[:, 0] - s * q[:, 1], s * q[:, 0] + c * q[:, 1]])
    return np.hypot(*(p - fitted).T)


@dataclass
class FormationMetrics:
    """Per tick (T,) and per sub-swarm (T, S) series; NaN where a sub-swarm has no members."""
    time_s: np.ndarray
    min_separation_within_m: np.ndarray   # (T,)
    min_separation_between_m: np.ndarray  # (T,)
    velocity_correlation: np.ndarray      # (T, S) mean pairwise cosine of ground velocities
    largest_cluster_fraction: np.ndarray  # (T, S) largest connected group / live members
    neighbourhood_retention: np.ndarray   # (T, S) neighbourhood size / size at the first tick
    slot_error_p95_b: np.ndarray          # (T, S) 95th percentile of the slot error, in b
    min_agl_m: np.ndarray                 # (T,) lowest height above ground (NaN without terrain)
    near_miss_pairs_within: int
    near_miss_pairs_between: int
    slot_errors_b: np.ndarray             # every (UAV, tick) slot error, in b
    b: float

    def summary(self) -> dict:
        def low(values):
            values = values[np.isfinite(values)]
            return float(values.min()) if values.size else float("nan")
        return dict(
            min_separation_b=low(self.min_separation_within_m) / self.b,
            min_separation_between_b=low(self.min_separation_between_m) / self.b,
            near_miss_pairs=self.near_miss_pairs_within,
            near_miss_pairs_between=self.near_miss_pairs_between,
            velocity_correlation_min=low(self.velocity_correlation),
            largest_cluster_fraction_min=low(self.largest_cluster_fraction),
            neighbourhood_retention_min=low(self.neighbourhood_retention),
            slot_error_p95_b=(float(np.percentile(self.slot_errors_b, 95))
                              if self.slot_errors_b.size else float("nan")),
            slot_error_max_b=float(self.slot_errors_b.max()) if self.slot_errors_b.size else float("nan"),
            min_agl_m=low(self.min_agl_m))


def formation_metrics(ticks, position, alive, subswarm, design, params, step_s, ground=None,
                      same_subswarm=True) -> FormationMetrics:
    """The formation measures from recorded states: ticks (T,), position (T, n, 3), alive
    (T, n) (flying), subswarm (n,), design (n, 3) the designed slots (forward, left, up, m,
    in any common origin: the layout's body offsets), params the model parameters (b and
    the detection range, the link of a cluster); ground(x, y) -> elevation for the height
    above ground (None: flat ground at 0 m). The slot error is the distance from the designed
    slot after the best fit of the design (turned about the vertical, moved) onto the
    sub-swarm: its shape in space, heights included.
    Neighbourhood retention is measured while a sub-swarm still has all its members
    (members that landed at the end leave their neighbours with fewer, rightly)."""
    ticks = np.asarray(ticks)
    position = np.asarray(position, dtype=float)
    alive = np.asarray(alive, dtype=bool)
    subswarm = np.asarray(subswarm, dtype=np.int64)
    design = np.asarray(design, dtype=float)
    b = float(params[m.P_B])
    rows, n = alive.shape
    groups = np.unique(subswarm)
    near_within = np.zeros((n, n), dtype=np.bool_)
    near_between = np.zeros((n, n), dtype=np.bool_)
    within = np.full(rows, np.nan)
    between = np.full(rows, np.nan)
    vcorr = np.full((rows, len(groups)), np.nan)
    cluster = np.full((rows, len(groups)), np.nan)
    retention = np.full((rows, len(groups)), np.nan)
    slot_p95 = np.full((rows, len(groups)), np.nan)
    agl = np.full(rows, np.nan)
    errors = []
    first_size = np.full(len(groups), np.nan)
    states = np.zeros((n, m.STATE_SIZE))
    for t in range(rows):
        live = np.ascontiguousarray(alive[t])
        if not live.any():
            continue
        pos = np.ascontiguousarray(position[t])
        w, bt, root = _pair_measures(pos, live, subswarm, b, params[m.P_RANGE], NEAR_MISS_B * b,
                                     near_within, near_between)
        within[t] = w if np.isfinite(w) else np.nan
        between[t] = bt if np.isfinite(bt) else np.nan
        height = pos[:, 2] - (ground(pos[:, 0], pos[:, 1]) if ground is not None else 0.0)
        agl[t] = height[live].min()
        states[:, :3] = pos
        if t + 1 < rows:
            velocity = (position[t + 1, :, :2] - pos[:, :2]) / (step_s * max(ticks[t + 1] - ticks[t], 1))
        heading = np.arctan2(velocity[:, 1], velocity[:, 0])
        states[:, m.HEADING] = heading
        ids, req, count = oracle_neighbours(states, live, subswarm, same_subswarm, params)
        for gi, g in enumerate(groups):
            members = np.flatnonzero(live & (subswarm == g))
            if not len(members):
                continue
            _, sizes = np.unique(root[members], return_counts=True)
            cluster[t, gi] = sizes.max() / len(members)
            moving = members[alive[min(t + 1, rows - 1), members]] if t + 1 < rows else members
            if len(moving) >= 2:
                unit = velocity[moving] / np.maximum(np.hypot(*velocity[moving].T), 1e-9)[:, None]
                total = unit.sum(axis=0)
                k = len(moving)
                vcorr[t, gi] = (float(total @ total) - k) / (k * (k - 1))
            complete = len(members) == int(np.sum(subswarm == g))
            size = count[members].mean()
            if t == 0:
                first_size[gi] = size
            if complete and first_size[gi] > 0:
                retention[t, gi] = size / first_size[gi]
            if len(members) >= 3:
                err = _procrustes_error(pos[members, :2], design[members, :2])
                vertical = (pos[members, 2] - pos[members, 2].mean()) - (
                    design[members, 2] - design[members, 2].mean())
                err = np.hypot(err, vertical) / b
                errors.append(err)
                slot_p95[t, gi] = np.percentile(err, 95)
    return FormationMetrics(ticks.astype(float) * step_s, within, between, vcorr, cluster,
                            retention, slot_p95, agl, int(near_within.sum()),
                            int(near_between.sum()),
                            np.concatenate(errors) if errors else np.zeros(0), b)
