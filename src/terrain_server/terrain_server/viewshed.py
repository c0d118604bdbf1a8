"""Intervisibility and hideability kernels (numba).

The line-of-sight model is the reference-plane sweep of Wang, Robinson and White,
"Generating viewsheds without using sightlines" (PE&RS 66(1), 2000), in the "edge"
interpolation that GDAL's viewshed uses by default. Cells are swept outward from the
observer, row by row; each cell's horizon height is extrapolated from the two already
swept neighbours that bracket the sight line, so a whole viewshed costs one pass.
Heights are taken relative to the observer's eye and lowered by the curvature/refraction
drop  curvature_coeff * d^2 / EARTH_DIAMETER  (coeff 0.75 = the 4/3-earth radio horizon,
1.0 = geometric earth, 0 = flat earth).

Near the observer the convention is that of GDAL up to 3.9 (Debian 12 ships 3.6): the
observer's own cell and its two row neighbours are always seen; the three cells of each
adjacent row are seen over the observer's ground height.

For a cell at height h whose horizon height is Z, a target t metres above the ground is
visible when h + t >= Z, so the masked altitude (lowest visible AGL) is max(0, Z - h).
"""
import numpy as np
from numba import njit, prange

EARTH_DIAMETER = 2.0 * 6378137.0   # WGS84 semi-major axis x 2, as GDAL takes it from the CRS
NOT_IN_RANGE = np.inf              # masked AGL of a cell outside the sensor's range


class SweepTables:
    """Per-offset constants of a sweep, shared by every observer with the same range."""

    def __init__(self, max_dist, cell_size, curvature_coeff):
        k = int(np.floor(max_dist / cell_size))
        self.k = k
        off = np.arange(k + 1, dtype=np.float64)
        d2 = (off[:, None] ** 2 + off[None, :] ** 2) * cell_size * cell_size
        # drop[dy, dx]: curvature/refraction drop at that offset, metres
        self.drop = curvature_coeff / EARTH_DIAMETER * d2
        # last_dx[dy]: largest dx still within range on that row (-1: row out of range)
        inside = d2 <= max_dist * max_dist
        self.last_dx = np.where(inside.any(axis=1), inside.sum(axis=1) - 1, -1).astype(np.int64)
        # inv[j] = 1 / (j - 1) for the extrapolation steps (inv[0], inv[1] unused)
        self.inv = np.zeros(k + 2)
        self.inv[2:] = 1.0 / np.arange(1, k + 1)
        self.surface = self.masked = None   # scratch windows, allocated on first use


@njit(cache=True)
def sweep(elev, r0, c0, eye_height, drop, last_dx, inv, surface, masked, target_height, store_masked=True):
    """Viewshed of one observer on `elev` (rows, cols), into window buffers.

    The window is centred on (r0, c0) with half-size k = len(last_dx) - 1: buffer entry
    [k + dr, k + dc] is grid cell (r0 + dr, c0 + dc). `masked` receives the masked
    altitude (metres AGL; NOT_IN_RANGE outside range or off the grid); `surface` is
    scratch for horizon heights (with store_masked=False `masked` is left untouched).
    Returns the number of in-range cells (the observer's included) on which a target
    `target_height` above ground is visible."""
    rows, cols = elev.shape
    k = last_dx.shape[0] - 1
    eye = elev[r0, c0] + eye_height
    if store_masked:
        masked[:, :] = NOT_IN_RANGE
    seen = 0
    for vdir in (-1, 1):
        for dy in range(0, k + 1):
            if vdir == 1 and dy == 0:
                continue  # the observer's row is swept once, in the upward pass
            r = r0 + vdir * dy
            if r < 0 or r >= rows or last_dx[dy] < 0:
                break
            br = k + vdir * dy
            bprev = k + vdir * (dy - 1)  # buffer row nearer the observer
            for hdir in (-1, 1):
                stop = min(last_dx[dy], c0 if hdir < 0 else cols - 1 - c0)
                for dx in range(1 if hdir > 0 else 0, stop + 1):
                    c = c0 + hdir * dx
                    bc = k + hdir * dx
                    h = elev[r, c] - drop[dy, dx] - eye
                    if dy == 0 and dx <= 1:
                        z = h  # the observer's cell and its row neighbours are seen
                    elif dy == 1 and dx <= 1:
                        # the next rows' neighbours are seen over the observer's own
                        # ground (GDAL <= 3.9 convention; GDAL 3.10 sees them always)
                        z = surface[bprev, k]
                    elif dy == 0:
                        # along a row: extrapolate the horizon from the cell before
                        z = surface[br, bc - hdir] * dx * inv[dx]
                    elif dx == 0:
                        z = surface[bprev, bc] * dy * inv[dy]
                    elif dx == dy:
                        z = surface[bprev, bc - hdir] * dx * inv[dx]
                    elif dx > dy:
                        z = (surface[bprev, bc - hdir] * dy + surface[br, bc - hdir] * (dx - dy)) * inv[dx]
                    else:
                        z = (surface[bprev, bc - hdir] * dx + surface[bprev, bc] * (dy - dx)) * inv[dy]
                    if z > h:
                        if store_masked:
                            masked[br, bc] = z - h
                        surface[br, bc] = z
                        if z - h <= target_height:
                            seen += 1
                    else:
                        if store_masked:
                            masked[br, bc] = 0.0
                        surface[br, bc] = h
                        seen += 1
    return seen


def viewshed_window(elev, r0, c0, eye_height, tables):
    """Masked altitude around one observer, clipped to the grid: (window, row0, col0), where
    window[i, j] is grid cell (row0 + i, col0 + j). The window is a view of scratch memory
    held by `tables`: copy it before the next call with the same tables."""
    k = tables.k
    n = 2 * k + 1
    if tables.surface is None:
        tables.surface = np.empty((n, n))
        tables.masked = np.empty((n, n))
    sweep(elev, r0, c0, eye_height, tables.drop, tables.last_dx, tables.inv,
          tables.surface, tables.masked, 0.0)
    rows, cols = elev.shape
    rlo, rhi = max(r0 - k, 0), min(r0 + k + 1, rows)
    clo, chi = max(c0 - k, 0), min(c0 + k + 1, cols)
    return tables.masked[rlo - r0 + k:rhi - r0 + k, clo - c0 + k:chi - c0 + k], rlo, clo


def viewshed_masked_agl(elev, r0, c0, eye_height, max_dist, cell_size, curvature_coeff, tables=None):
    """Masked altitude over the whole grid for one observer (NOT_IN_RANGE out of range)."""
    tables = tables or SweepTables(max_dist, cell_size, curvature_coeff)
    window, rlo, clo = viewshed_window(elev, r0, c0, eye_height, tables)
    out = np.full(elev.shape, NOT_IN_RANGE)
    out[rlo:rlo + window.shape[0], clo:clo + window.shape[1]] = window
    return out


def hideability(elev, radius, cell_size, observer_height, clearance, curvature_coeff, progress=None):
    """For every cell, how many cells within `radius` (itself excluded) have an observer,
    `observer_height` above their ground, that sees a vehicle `clearance` above this cell.

    Line of sight between two points is symmetric, so the count is taken from the vehicle's
    side: one sweep per cell with the eye at the vehicle and targets at observer height.
    `progress(fraction)` is called after each block of rows."""
    t = SweepTables(radius, cell_size, curvature_coeff)
    elev = np.ascontiguousarray(elev, dtype=np.float64)
    out = np.zeros(elev.shape, dtype=np.float32)
    rows = elev.shape[0]
    blocks = 10 if progress else 1
    edges = np.linspace(0, rows, blocks + 1).astype(np.int64)
    for lo, hi in zip(edges[:-1], edges[1:]):
        _hideability_rows(elev, lo, hi, clearance, observer_height, t.drop, t.last_dx, t.inv, out)
        if progress:
            progress(hi / rows)
    return out


@njit(cache=True, parallel=True)
def _hideability_rows(elev, row_lo, row_hi, clearance, observer_height, drop, last_dx, inv, out):
    cols = elev.shape[1]
    n = 2 * (last_dx.shape[0] - 1) + 1
    for r in prange(row_lo, row_hi):
        surface = np.empty((n, n))
        masked = np.empty((1, 1))  # unused: only counts are needed
        for c in range(cols):
            out[r, c] = sweep(elev, r, c, clearance, drop, last_dx, inv, surface, masked,
                              observer_height, False) - 1  # the cell itself
