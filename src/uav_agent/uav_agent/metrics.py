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
from dataclasses import dataclass

import numba as nb
import numpy as np

from . import model as m
from .swarm import oracle_neighbours

THRESHOLD = 0.2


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
