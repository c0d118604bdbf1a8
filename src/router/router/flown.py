"""The thesis' measures of merit (eq. 3.3-3.5) of flown tracks, not of planned paths: what a
routing decision cost once the swarm has flown it (issue 17's out-of-sample figure).

Each UAV's track (its positions at every simulation step while alive) is measured on the
planner's layers: PATH the metres flown, CLIMB the positive steps of the ground (+ the set
clearance, a constant) between consecutive cells entered, DETECT, KILL and TERRAIN the
layer values of every cell entered (a cell left and entered again counts again, as a
planned path crossing it twice does). Steps of a few tens of metres on 90 m cells enter
every cell the track crosses but for corners clipped by less than a step."""
import numpy as np

from path_planner.evaluate import cost_risk


def track_measures(xy, alive, surface):
    """(n, 5) measures of each UAV's track: xy (T, n, >= 2) metres in the map frame, alive
    (T, n) booleans; a UAV off the map at a step is measured up to the map's edge cell."""
    T, n = alive.shape
    out = np.zeros((n, 5))
    cs = surface.cell_size
    for u in range(n):
        pts = xy[alive[:, u], u, :2]
        if len(pts) < 2:
            continue
        out[u, 0] = float(np.hypot(*np.diff(pts, axis=0).T).sum())
        cols = np.clip(np.floor((pts[:, 0] - surface.origin_x) / cs).astype(np.int64), 0, surface.cols - 1)
        rows = np.clip(surface.rows - 1 - np.floor((pts[:, 1] - surface.origin_y) / cs).astype(np.int64),
                       0, surface.rows - 1)
        entered = np.ones(len(pts), dtype=bool)
        entered[1:] = (rows[1:] != rows[:-1]) | (cols[1:] != cols[:-1])
        r, c = rows[entered], cols[entered]
        out[u, 1] = float(np.clip(np.diff(surface.elevation[r, c]), 0.0, None).sum())
        out[u, 2] = float(surface.detect[r, c].sum())
        out[u, 3] = float(surface.kill[r, c].sum())
        out[u, 4] = float(surface.terrain[r, c].sum())
    return out


def flown_cost(xy, alive, subswarm, surface, weights):
    """The mission's flown cost: per sub-swarm the mean weighted cost + risk of its UAVs'
    tracks (the router charges a route once, not once per UAV), summed over sub-swarms.
    Returns (cost, per-sub-swarm costs)."""
    measures = track_measures(xy, alive, surface)
    w = weights.as_array()
    per_uav = np.array([sum(cost_risk(m, w)) for m in measures])
    per_subswarm = {int(s): float(per_uav[subswarm == s].mean()) for s in np.unique(subswarm)}
    return float(sum(per_subswarm.values())), per_subswarm
