"""Guide paths for the MOEA's initial population (beyond the thesis): the lattice solved on
the planning grid (factor 1) or on a grid `factor` times coarser, its path simplified to
its turning points. It gives the population the right route class (which side of a threat
or ridge to pass) from the start, which the thesis operators alone find on some triplets
only; the MOEA and the polish then refine it on the real grid."""
import numpy as np

from . import lattice
from .problem import Surface


def coarse_surface(surface, factor):
    """Block means of the layers (elevation), and block means x factor of the per-cell
    counts, since a leg crosses about `factor` fine cells per coarse one."""
    rows = surface.rows // factor * factor
    cols = surface.cols // factor * factor

    def reduce(a):
        return a[:rows, :cols].reshape(rows // factor, factor, cols // factor, factor).mean(axis=(1, 3))
    return Surface(reduce(surface.elevation), reduce(surface.detect) * factor, reduce(surface.kill) * factor,
                   reduce(surface.terrain) * factor, surface.cell_size * factor, surface.clearance)


def turning_points(cells):
    """Drop waypoints where the path goes straight on."""
    keep = [0]
    for i in range(1, len(cells) - 1):
        a = cells[i] - cells[keep[-1]]
        b = cells[i + 1] - cells[i]
        if a[0] * b[1] - a[1] * b[0] != 0 or a[0] * b[0] + a[1] * b[1] < 0:
            keep.append(i)
    keep.append(len(cells) - 1)
    return keep


def coarse_guide(surface, s, m, e, weights, turn_limit, factor=3, margin=6, reach=2, turn_radius_cells=0.0):
    """(cells (n, 2) on the fine grid, index of the mid), or None if there is no guide;
    turn_radius_cells: the vehicle's turn radius in fine cells (the lattice's leg rule)."""
    coarse = surface if factor == 1 else coarse_surface(surface, factor)
    cs = [np.minimum(np.asarray(p) // factor, [coarse.rows - 1, coarse.cols - 1]) for p in (s, m, e)]
    if len({tuple(c) for c in cs}) < 3:
        return None
    cost, path = lattice.solve_triplet(coarse, *cs, weights, turn_limit, margin=margin, reach=reach,
                                       turn_radius_cells=turn_radius_cells / factor)
    if len(path) == 0 or not np.isfinite(cost):
        return None
    mid_at = int(np.flatnonzero((path == cs[1]).all(axis=1))[0])
    keep = turning_points(path)
    if mid_at not in keep:
        keep = sorted(set(keep) | {mid_at})
    fine = path[keep] * factor + factor // 2
    fine[0], fine[-1] = s, e
    fine[keep.index(mid_at)] = m
    return fine.astype(np.int64), keep.index(mid_at)
