"""Cost layers of the planning grid, their content hash, and the on-disk cache.

Layers (float32, rows x cols):
  elevation   metres MSL
  detect      number of threats whose radar sees a vehicle at set clearance over the cell
              (inside detect radius)
  kill        sum of lethality of threats inside whose kill radius the vehicle is seen
  terrain     hideability: cells within R whose ground observer sees the vehicle
  masked_agl  lowest AGL at which any threat (in detect range) sees the cell; inf if none
Per threat, the masked altitude over its range is kept too (`threat_masked_agl`), so that
visibility queries can be answered for any clearance.
"""
import hashlib
import json
import os
import time
from dataclasses import dataclass

import numpy as np

from . import viewshed
from .dem import Terrain
from .errors import TerrainInputError
from .grid import Grid
from .raster import segment_cells

LAYER_VERSION = "layers-v1"   # bump when a kernel changes what it computes
POPUP_AVOID_WEIGHT = 20.0     # a revealed pop-up threat: its kill zone is avoided, not traded against path length


@dataclass(frozen=True)
class LayerParams:
    clearance: float = 60.0            # metres AGL the vehicles fly at
    hideability_radius: float = 7500.0 # metres
    observer_height: float = 2.0       # hideability observer eye height, metres AGL
    curvature_coeff: float = 0.75      # 0.75 = 4/3 earth radio horizon

    def validate(self):
        if not np.isfinite(self.clearance) or self.clearance < 0:
            raise TerrainInputError(f"clearance: must be >= 0 m, got {self.clearance}")
        if not np.isfinite(self.hideability_radius) or self.hideability_radius <= 0:
            raise TerrainInputError(f"hideability_radius: must be > 0 m, got {self.hideability_radius}")
        if not np.isfinite(self.observer_height) or self.observer_height < 0:
            raise TerrainInputError(f"observer_height: must be >= 0 m, got {self.observer_height}")
        if not np.isfinite(self.curvature_coeff) or not 0 <= self.curvature_coeff <= 2:
            raise TerrainInputError(f"curvature_coeff: must be in [0, 2], got {self.curvature_coeff}")


@dataclass
class Layers:
    grid: Grid
    threats: list
    params: LayerParams
    content_hash: str
    elevation: np.ndarray
    detect: np.ndarray
    kill: np.ndarray
    terrain: np.ndarray
    masked_agl: np.ndarray
    threat_masked_agl: np.ndarray      # (n_threats, rows, cols) float32
    from_cache: bool = False           # loaded from the layer cache, not computed

    def summary(self) -> str:
        g = self.grid
        return (f"grid {g.rows} x {g.cols} at {g.cell_size:g} m ({g.crs}); elevation "
                f"{self.elevation.min():.0f}..{self.elevation.max():.0f} m; {len(self.threats)} threats; "
                f"cells seen by a threat at {self.params.clearance:g} m AGL: {int((self.detect > 0).sum())}; "
                f"in a kill zone: {int((self.kill > 0).sum())}; hideability mean "
                f"{self.terrain.mean():.1f} max {self.terrain.max():.0f}; hash {self.content_hash[:12]}")

    # --- queries -----------------------------------------------------------------------
    def cells_of(self, points, where="points"):
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        bad = ~np.isfinite(pts).all(axis=1)
        if bad.any():
            raise TerrainInputError(f"{where}[{int(np.argmax(bad))}]: coordinates must be finite")
        off = ~self.grid.contains(pts[:, 0], pts[:, 1])
        if off.any():
            i = int(np.argmax(off))
            raise TerrainInputError(
                f"{where}[{i}]: ({pts[i, 0]:.1f}, {pts[i, 1]:.1f}) m is off the grid "
                f"[0, {self.grid.width:.0f}] x [0, {self.grid.height:.0f}] m")
        return self.grid.cell_of(pts[:, 0], pts[:, 1])

    def seen_by(self, rows, cols, clearance):
        """Boolean (n_threats, n_cells): which threats see a vehicle `clearance` m AGL."""
        if len(self.threats) == 0:
            return np.zeros((0, len(rows)), dtype=bool)
        return self.threat_masked_agl[:, rows, cols] <= clearance

    def query_points(self, points, clearance):
        rows, cols = self.cells_of(points)
        seen = self.seen_by(rows, cols, clearance)
        return dict(
            visible=[[self.threats[t].name for t in np.flatnonzero(seen[:, i])] for i in range(len(rows))],
            max_masked_agl=self._min_masked(rows, cols),
            hideability=self.terrain[rows, cols].astype(float),
            exposure_length=np.zeros(len(rows)))

    def query_segments(self, points, clearance):
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        if len(pts) < 2:
            raise TerrainInputError("points: segment mode needs at least 2 points")
        self.cells_of(pts)
        out = dict(visible=[], max_masked_agl=[], hideability=[], exposure_length=[])
        for (x0, y0), (x1, y1) in zip(pts[:-1], pts[1:]):
            rows, cols, lengths = segment_cells(self.grid, x0, y0, x1, y1)
            seen = self.seen_by(rows, cols, clearance)
            out["visible"].append([self.threats[t].name for t in np.flatnonzero(seen.any(axis=1))])
            out["max_masked_agl"].append(float(np.min(self._min_masked(rows, cols))) if len(rows) else np.inf)
            out["hideability"].append(float(self.terrain[rows, cols].sum()))
            exposed = seen.any(axis=0) if seen.shape[0] else np.zeros(len(rows), bool)
            out["exposure_length"].append(float(lengths[exposed].sum()))
        return out

    def known(self, indices, avoid=(), avoid_weight=1.0, avoid_margin_m=0.0) -> "Layers":
        """The layers as a planner knows them when only the threats `indices` are known (a
        pop-up threat is added when it reveals itself): detect, kill and masked_agl summed
        again from the per-threat masks already computed, no viewshed recomputed. The kill
        rings of the threats in `avoid`, widened by avoid_margin_m (a formation's half-width:
        its outer slots must stay out too), weigh avoid_weight times their lethality over
        every cell, seen or masked."""
        indices = sorted(int(i) for i in indices)
        avoid = {int(i) for i in avoid}
        grid = self.grid
        rr, cc = np.mgrid[0:grid.rows, 0:grid.cols]
        cx, cy = grid.centre_of(rr, cc)
        detect = np.zeros(self.elevation.shape, np.float32)
        kill = np.zeros(self.elevation.shape, np.float32)
        for i in indices:
            threat = self.threats[i]
            seen = self.threat_masked_agl[i] <= self.params.clearance
            tx, ty = grid.centre_of(*(int(v) for v in grid.cell_of(threat.x, threat.y)))
            detect += seen
            inside = np.hypot(cx - tx, cy - ty) <= threat.kill_radius
            if i in avoid:       # the whole widened ring: a formation threading masked cells still has slots seen
                ring = np.hypot(cx - tx, cy - ty) <= threat.kill_radius + avoid_margin_m
                kill += ring * np.float32(threat.lethality * avoid_weight)
            else:
                kill += (seen & inside) * np.float32(threat.lethality)
        masked = (self.threat_masked_agl[indices].min(axis=0) if indices
                  else np.full(self.elevation.shape, np.inf, np.float32))
        recipe = f"{self.content_hash}:known:{indices}:avoid:{sorted(avoid)}x{avoid_weight}+{avoid_margin_m}"
        digest = hashlib.sha256(recipe.encode()).hexdigest()
        same = len(indices) == len(self.threats) and not (avoid and avoid_weight != 1.0)
        return Layers(grid, [self.threats[i] for i in indices], self.params, self.content_hash if same else digest,
                      self.elevation, detect, kill, self.terrain, masked.astype(np.float32),
                      self.threat_masked_agl[indices])

    def visible_threats(self) -> list:
        """Indices of the threats known at take-off (not hidden)."""
        return [i for i, t in enumerate(self.threats) if not t.hidden]

    def planned(self, known, avoid_margin_m=0.0) -> "Layers":
        """The layers a plan is made on when the threats `known` are known: the hidden
        (pop-up) ones among them have their kill rings avoided (POPUP_AVOID_WEIGHT, widened
        by avoid_margin_m). One rule for the terrain server's take-off layers, the planners'
        goals and the batch engine."""
        known = sorted(int(k) for k in known)
        revealed = [k for k in known if self.threats[k].hidden]
        return self.known(known, revealed, POPUP_AVOID_WEIGHT, avoid_margin_m)

    def _min_masked(self, rows, cols):
        if len(self.threats) == 0:
            return np.full(len(rows), np.inf)
        return self.threat_masked_agl[:, rows, cols].min(axis=0).astype(float)


def content_hash(terrain: Terrain, threats, params: LayerParams) -> str:
    recipe = dict(version=LAYER_VERSION, source_hash=terrain.source_hash, grid=terrain.grid.as_dict(),
                  threats=[t.layer_dict() for t in threats], params=params.__dict__)
    return hashlib.sha256(json.dumps(recipe, sort_keys=True).encode()).hexdigest()


def compute_layers(terrain: Terrain, threats, params: LayerParams, progress=None) -> Layers:
    """Compute every layer. `progress(text)` is called as work proceeds."""
    params.validate()
    say = progress or (lambda text: None)
    grid = terrain.grid
    elev = terrain.elevation.astype(np.float64)
    n = len(threats)
    threat_masked = np.full((n, grid.rows, grid.cols), np.inf, dtype=np.float32)
    detect = np.zeros(elev.shape, np.float32)
    kill = np.zeros(elev.shape, np.float32)
    rr, cc = np.mgrid[0:grid.rows, 0:grid.cols]
    cx, cy = grid.centre_of(rr, cc)
    for i, threat in enumerate(threats):
        t0 = time.perf_counter()
        tr, tc = (int(v) for v in grid.cell_of(threat.x, threat.y))
        masked = viewshed.viewshed_masked_agl(elev, tr, tc, threat.antenna_height, threat.detect_radius,
                                              grid.cell_size, params.curvature_coeff)
        threat_masked[i] = masked
        seen = masked <= params.clearance
        tx, ty = grid.centre_of(tr, tc)
        dist = np.hypot(cx - tx, cy - ty)
        detect += seen
        kill += (seen & (dist <= threat.kill_radius)) * np.float32(threat.lethality)
        say(f"threat {i + 1}/{n} '{threat.name}': {int(seen.sum())} cells seen at "
            f"{params.clearance:g} m AGL ({time.perf_counter() - t0:.2f} s)")
    t0 = time.perf_counter()
    say(f"hideability: {grid.rows * grid.cols} cells, R = {params.hideability_radius:g} m ...")
    terrain_layer = viewshed.hideability(
        elev, params.hideability_radius, grid.cell_size, params.observer_height, params.clearance,
        params.curvature_coeff, progress=lambda f: say(f"hideability {100 * f:.0f} %"))
    say(f"hideability done in {time.perf_counter() - t0:.2f} s")
    masked_agl = threat_masked.min(axis=0) if n else np.full(elev.shape, np.inf, np.float32)
    return Layers(grid, list(threats), params, content_hash(terrain, threats, params),
                  terrain.elevation.astype(np.float32), detect, kill, terrain_layer,
                  masked_agl.astype(np.float32), threat_masked)


def load_or_compute(terrain: Terrain, threats, params: LayerParams, cache_dir: str, progress=None) -> Layers:
    """Layers from the cache when every input matches, else computed and cached."""
    say = progress or (lambda text: None)
    key = content_hash(terrain, threats, params)
    path = os.path.join(cache_dir, f"layers_{key[:24]}.npz") if cache_dir else None
    if path and os.path.isfile(path):
        try:
            with np.load(path) as data:
                layers = Layers(terrain.grid, list(threats), params, key,
                                **{name: data[name] for name in
                                   ("elevation", "detect", "kill", "terrain", "masked_agl", "threat_masked_agl")},
                                from_cache=True)
            say(f"layers loaded from cache {path}")
            return layers
        except (OSError, ValueError, KeyError) as exc:
            say(f"cache file {path} unreadable ({exc}); recomputing")
    layers = compute_layers(terrain, threats, params, progress)
    if path:
        os.makedirs(cache_dir, exist_ok=True)
        tmp = path + ".tmp.npz"
        np.savez(tmp, elevation=layers.elevation, detect=layers.detect, kill=layers.kill,
                 terrain=layers.terrain, masked_agl=layers.masked_agl,
                 threat_masked_agl=layers.threat_masked_agl)
        os.replace(tmp, path)  # atomic: a crash never leaves a half-written cache file
        say(f"layers cached in {path}")
    return layers
