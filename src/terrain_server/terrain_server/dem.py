"""Terrain sources: real DEMs through rasterio (GDAL), and seeded synthetic terrains.

Every source returns a `Terrain`: a float32 elevation array (metres MSL, row 0 north) on a
square-cell projected `Grid`. Geographic DEMs are reprojected to the UTM zone of their
centre and resampled to the requested cell size.

Void rule (documented in README): void cells (the file's nodata value, or non-finite) are
filled by GDAL's FillNodata (inverse-distance interpolation from the nearest valid cells,
search distance 100 source cells, no smoothing); voids farther than that from any valid
cell take the lowest valid elevation of the file. Both counts are reported in `notes`.
"""
import hashlib
import os
from dataclasses import dataclass, field

import numpy as np

from .errors import TerrainInputError
from .grid import Grid

FEET = 0.3048
FILL_SEARCH_CELLS = 100


@dataclass
class Terrain:
    elevation: np.ndarray           # float32 (rows, cols), metres MSL
    grid: Grid
    source: str                     # file path or synthetic description
    source_hash: str                # sha256 of the file, or of the synthetic recipe
    notes: list = field(default_factory=list)  # human-readable facts for the log


def file_sha256(path: str) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def load_dem(path: str, cell_size: float) -> Terrain:
    """Read any GDAL raster, reproject to a metric grid of `cell_size` metres."""
    import rasterio
    from rasterio.errors import RasterioIOError

    if cell_size <= 0 or not np.isfinite(cell_size):
        raise TerrainInputError(f"cell_size: must be a positive number of metres, got {cell_size}")
    if not os.path.isfile(path):
        raise TerrainInputError(f"dem_path: no such file: {path}")
    if not os.access(path, os.R_OK):
        raise TerrainInputError(f"dem_path: file is not readable: {path}")
    try:
        src = rasterio.open(path)
    except RasterioIOError as exc:
        raise TerrainInputError(f"dem_path: {path} is not a raster GDAL can read ({exc})") from None
    with src:
        if src.crs is None:
            raise TerrainInputError(
                f"dem_path: {path} has no coordinate reference system; "
                "georeference it (e.g. gdal_edit.py -a_srs EPSG:4326) before use")
        data = src.read(1, masked=False).astype(np.float64)
        void = ~np.isfinite(data)
        if src.nodata is not None:
            void |= data == src.nodata
        notes = [f"read {path}: {src.width} x {src.height} cells, driver {src.driver}, CRS {src.crs}"]
        data, fill_notes = _fill_voids(data, void)
        notes += fill_notes
        elevation, grid, reproj_note = _to_metric_grid(data, src, cell_size)
        notes.append(reproj_note)
    return Terrain(elevation.astype(np.float32), grid, path, file_sha256(path), notes)


def _fill_voids(data: np.ndarray, void: np.ndarray):
    n_void = int(void.sum())
    if n_void == 0:
        return data, ["voids: none"]
    if n_void == void.size:
        raise TerrainInputError("dem_path: every cell of the DEM is a void (nodata)")
    from rasterio.fill import fillnodata
    lowest = float(data[~void].min())
    work = np.where(void, lowest, data).astype(np.float32)
    filled = fillnodata(work, mask=(~void).astype(np.uint8),
                        max_search_distance=FILL_SEARCH_CELLS, smoothing_iterations=0)
    # fillnodata leaves cells it could not reach untouched: they keep `lowest`.
    unreachable = int(np.sum(void & (filled == lowest)))
    return filled.astype(np.float64), [
        f"voids: {n_void} cells filled by inverse-distance interpolation "
        f"({unreachable} beyond {FILL_SEARCH_CELLS} cells set to the lowest elevation {lowest:.0f} m)"]


def utm_epsg(lon: float, lat: float) -> int:
    zone = int(np.floor((lon + 180.0) / 6.0)) % 60 + 1
    return (32600 if lat >= 0 else 32700) + zone


def _to_metric_grid(data, src, cell_size):
    from rasterio.crs import CRS
    from rasterio.warp import Resampling, calculate_default_transform, reproject, transform_bounds

    if src.crs.is_geographic:
        west, south, east, north = transform_bounds(src.crs, "EPSG:4326", *src.bounds)
        dst_crs = CRS.from_epsg(utm_epsg((west + east) / 2, (south + north) / 2))
    else:
        dst_crs = src.crs
    transform, width, height = calculate_default_transform(
        src.crs, dst_crs, src.width, src.height, *src.bounds, resolution=cell_size)
    out = np.full((height, width), np.nan, dtype=np.float64)
    reproject(data, out, src_transform=src.transform, src_crs=src.crs, src_nodata=None,
              dst_transform=transform, dst_crs=dst_crs, dst_nodata=np.nan,
              resampling=Resampling.bilinear)
    out, row0, col0 = _crop_to_valid(out)
    if out.size == 0:
        raise TerrainInputError(
            f"cell_size: {cell_size} m is too coarse for this DEM (no full cell remains)")
    west = transform.c + col0 * transform.a
    north = transform.f + row0 * transform.e
    rows, cols = out.shape
    south = north - rows * cell_size
    grid = Grid(rows=rows, cols=cols, cell_size=float(cell_size), crs=dst_crs.to_string(),
                crs_origin_x=float(west), crs_origin_y=float(south))
    return out, grid, (f"reprojected to {grid.crs} at {cell_size:g} m: {rows} x {cols} cells, "
                       f"elevation {np.min(out):.0f} .. {np.max(out):.0f} m")


def _crop_to_valid(arr):
    """Shrink to a rectangle without NaN (a reprojected tile has empty corners)."""
    top, left = 0, 0
    bottom, right = arr.shape
    while top < bottom and left < right:
        view = np.isnan(arr[top:bottom, left:right])
        if not view.any():
            break
        edges = {"top": view[0].sum(), "bottom": view[-1].sum(),
                 "left": view[:, 0].sum(), "right": view[:, -1].sum()}
        worst = max(edges, key=edges.get)
        if worst == "top":
            top += 1
        elif worst == "bottom":
            bottom -= 1
        elif worst == "left":
            left += 1
        else:
            right -= 1
    return arr[top:bottom, left:right], top, left


def write_geotiff(path: str, terrain: Terrain) -> None:
    """Write the planning-grid elevation as a float32 GeoTIFF in the grid's CRS."""
    import rasterio
    from rasterio.transform import from_origin

    grid = terrain.grid
    crs = None if grid.crs == "local" else grid.crs
    transform = from_origin(grid.crs_origin_x + grid.origin_x,
                            grid.crs_origin_y + grid.origin_y + grid.height,
                            grid.cell_size, grid.cell_size)
    with rasterio.open(path, "w", driver="GTiff", width=grid.cols, height=grid.rows, count=1,
                       dtype="float32", crs=crs, transform=transform) as dst:
        dst.write(terrain.elevation.astype(np.float32), 1)


@dataclass(frozen=True)
class FractalRecipe:
    """The synthetic default terrain's recipe: the one home of its defaults (the terrain
    server's synthetic_* parameters take theirs from here)."""
    rows: int = 120
    cols: int = 120
    cell_size: float = 750.0        # metres
    relief: float = 1200.0          # metres from the lowest to the highest cell
    base: float = 300.0             # metres MSL of the lowest cell
    roughness: float = 2.2          # spectral exponent: power ~ 1 / f^roughness
    seed: int = 1


def synthetic_fractal(rows=FractalRecipe.rows, cols=FractalRecipe.cols, cell_size=FractalRecipe.cell_size,
                      relief=FractalRecipe.relief, base=FractalRecipe.base, roughness=FractalRecipe.roughness,
                      seed=FractalRecipe.seed) -> Terrain:
    """Seeded fractal relief: spectral synthesis with power ~ 1/f^roughness, scaled to
    [base, base + relief] metres."""
    for name, value in (("rows", rows), ("cols", cols)):
        if int(value) < 8:
            raise TerrainInputError(f"synthetic.{name}: need at least 8 cells, got {value}")
    if cell_size <= 0:
        raise TerrainInputError(f"cell_size: must be positive, got {cell_size}")
    if relief < 0:
        raise TerrainInputError(f"synthetic.relief: must be >= 0 m, got {relief}")
    rng = np.random.default_rng(seed)
    fy = np.fft.fftfreq(rows)[:, None]
    fx = np.fft.rfftfreq(cols)[None, :]
    freq = np.hypot(fx, fy)
    freq[0, 0] = 1.0
    amplitude = freq ** (-roughness)
    amplitude[0, 0] = 0.0
    phase = rng.uniform(0, 2 * np.pi, size=amplitude.shape)
    spectrum = amplitude * rng.normal(size=amplitude.shape) * np.exp(1j * phase)
    field_ = np.fft.irfft2(spectrum, s=(rows, cols))
    field_ = (field_ - field_.min()) / max(np.ptp(field_), 1e-12)
    elevation = (base + relief * field_).astype(np.float32)
    recipe = f"fractal rows={rows} cols={cols} cell={cell_size} relief={relief} base={base} r={roughness} seed={seed}"
    return Terrain(elevation, Grid(rows=int(rows), cols=int(cols), cell_size=float(cell_size)),
                   f"synthetic {recipe}", hashlib.sha256(recipe.encode()).hexdigest(),
                   [f"synthetic fractal terrain {rows} x {cols} at {cell_size:g} m, seed {seed}"])


# The plateau test of thesis 5.1.1: flat ground at 100 ft with two 1100 ft blocks lying
# across the straight legs start -> mid and mid -> end. Block rectangles are given as
# (row0, row1, col0, col1) fractions of the grid so that any size keeps the layout.
PLATEAU_BLOCKS = ((0.40, 0.60, 0.25, 0.35), (0.35, 0.55, 0.65, 0.75))
PLATEAU_POINTS = ((0.05, 0.55), (0.50, 0.45), (0.95, 0.55))  # (x, y) fractions: start, mid, end


def synthetic_plateaus(rows, cols, cell_size) -> Terrain:
    elevation = np.full((rows, cols), 100.0 * FEET, dtype=np.float32)
    for r0, r1, c0, c1 in PLATEAU_BLOCKS:
        elevation[int(r0 * rows):int(r1 * rows), int(c0 * cols):int(c1 * cols)] = 1100.0 * FEET
    recipe = f"plateaus rows={rows} cols={cols} cell={cell_size}"
    return Terrain(elevation, Grid(rows=int(rows), cols=int(cols), cell_size=float(cell_size)),
                   f"synthetic {recipe}", hashlib.sha256(recipe.encode()).hexdigest(),
                   ["thesis 5.1.1 plateau terrain: 100 ft ground, two 1100 ft blocks"])


def plateau_test_points(grid: Grid):
    """Start, mid and end map points (x, y) of the plateau test."""
    return [(fx * grid.width + grid.origin_x, fy * grid.height + grid.origin_y)
            for fx, fy in PLATEAU_POINTS]
