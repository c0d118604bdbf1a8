"""The map frame on the Earth: the one rule between WGS84 latitude/longitude (degrees) and
map metres (ENU, REP 103), for every package (terrain server, router, report, exports).

A georeferenced planning grid lies in a projected CRS (the UTM zone of a geographic DEM's
centre, or the DEM's own projected CRS); map (0, 0) is the point (crs_origin_x, crs_origin_y)
of that CRS. Synthetic terrain has no CRS ("local"): there, positions are map metres only.
Heights stay what the DEM gives: metres above mean sea level (AMSL), not ellipsoidal."""
import math
from dataclasses import dataclass

import numpy as np

from .errors import TerrainInputError
from .grid import Grid

WGS84 = "EPSG:4326"


class GeoError(TerrainInputError):
    """A position that cannot be placed on the map (its message names the entry)."""


@dataclass(frozen=True)
class MapFrame:
    """The projected CRS of a grid and where map (0, 0) is in it."""
    crs: str
    origin_e: float     # easting of map (0, 0) in `crs`, metres
    origin_n: float     # northing of map (0, 0) in `crs`, metres

    @classmethod
    def of(cls, grid):
        """The frame of a Grid or a swarm_msgs/GridInfo; None for synthetic ("local") terrain."""
        if not grid.crs or grid.crs == "local":
            return None
        return cls(str(grid.crs), float(grid.crs_origin_x), float(grid.crs_origin_y))

    def to_map(self, lon, lat):
        """WGS84 lon/lat degrees -> map x, y metres (floats for floats, arrays for arrays)."""
        from rasterio.warp import transform
        lon_a, lat_a = np.atleast_1d(np.asarray(lon, float)), np.atleast_1d(np.asarray(lat, float))
        e, n = transform(WGS84, self.crs, lon_a.tolist(), lat_a.tolist())
        x, y = np.asarray(e) - self.origin_e, np.asarray(n) - self.origin_n
        return (float(x[0]), float(y[0])) if np.ndim(lon) == 0 else (x, y)

    def to_lonlat(self, x, y):
        """Map x, y metres -> WGS84 lon, lat degrees."""
        from rasterio.warp import transform
        x_a, y_a = np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float))
        lon, lat = transform(self.crs, WGS84, (x_a + self.origin_e).tolist(), (y_a + self.origin_n).tolist())
        lon, lat = np.asarray(lon), np.asarray(lat)
        return (float(lon[0]), float(lat[0])) if np.ndim(x) == 0 else (lon, lat)


def _degrees(value, label, limit):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise GeoError(f"{label}: expected degrees (a finite number), got {value!r}")
    if abs(value) > limit:
        raise GeoError(f"{label}: {value!r} is beyond +-{limit:g} degrees")
    return float(value)


def _metres(value, label):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise GeoError(f"{label}: expected metres (a finite number), got {value!r}")
    return float(value)


POSITION_KEYS = ("x", "y", "lat", "lon")


def position_of(entry: dict, label: str, frame, grid: Grid = None, place: bool = True):
    """(x, y) map metres of a mapping with x/y (map metres) or lat/lon (WGS84 degrees); its
    other keys are ignored. frame: the terrain's MapFrame, or None on synthetic terrain
    (lat/lon refused there); grid: when given, a position off it is refused; place=False
    (the terrain not known yet): lat/lon is checked as degrees only and gives (nan, nan).
    Raises GeoError naming `label`."""
    has_xy, has_ll = ("x" in entry or "y" in entry), ("lat" in entry or "lon" in entry)
    if has_xy and has_ll:
        raise GeoError(f"{label}: give x/y (map metres) or lat/lon (degrees), not both")
    if has_xy:
        if "x" not in entry or "y" not in entry:
            raise GeoError(f"{label}: needs both x and y (map metres)")
        x, y = _metres(entry["x"], f"{label}.x"), _metres(entry["y"], f"{label}.y")
        where = f"({x:.0f}, {y:.0f}) m"
    elif has_ll:
        if "lat" not in entry or "lon" not in entry:
            raise GeoError(f"{label}: needs both lat and lon (degrees)")
        lat = _degrees(entry["lat"], f"{label}.lat", 90.0)
        lon = _degrees(entry["lon"], f"{label}.lon", 180.0)
        if not place:
            return math.nan, math.nan
        if frame is None:
            raise GeoError(f"{label}: lat/lon given but the terrain is synthetic (no geographic reference); "
                           "use x/y map metres, or fly on a DEM")
        x, y = frame.to_map(lon, lat)
        where = f"lat {lat:.6f}, lon {lon:.6f} (map ({x:.0f}, {y:.0f}) m)"
    else:
        raise GeoError(f"{label}: needs a position, x and y (map metres) or lat and lon (degrees)")
    if grid is not None and not bool(grid.contains(x, y)):
        raise GeoError(f"{label}: {where} is outside the map [{grid.origin_x:.0f}, "
                       f"{grid.origin_x + grid.width:.0f}] x [{grid.origin_y:.0f}, "
                       f"{grid.origin_y + grid.height:.0f}] m")
    return x, y
