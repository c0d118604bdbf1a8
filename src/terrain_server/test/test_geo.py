"""The one rule between WGS84 lat/lon and map metres (terrain_server.geo), and the refusals."""
import re

import numpy as np
import pytest

from terrain_server.dem import load_dem
from terrain_server.geo import GeoError, MapFrame, position_of
from terrain_server.grid import Grid

# three grids in different UTM zones and both hemispheres: (grid, a lat/lon inside it)
ZONES = [
    (Grid(100, 100, 750.0, crs="EPSG:32611", crs_origin_x=675000.0, crs_origin_y=4210000.0), (38.3, -114.8)),
    (Grid(100, 100, 750.0, crs="EPSG:32733", crs_origin_x=300000.0, crs_origin_y=6200000.0), (-34.1, 13.2)),
    (Grid(100, 100, 750.0, crs="EPSG:32654", crs_origin_x=350000.0, crs_origin_y=3950000.0), (35.9, 139.5)),
]


@pytest.mark.parametrize("grid, inside", ZONES)
def test_lat_lon_to_map_and_back_within_a_centimetre(grid, inside):
    frame = MapFrame.of(grid)
    rng = np.random.default_rng(3)
    x = rng.uniform(0.0, grid.width, 200)
    y = rng.uniform(0.0, grid.height, 200)
    lon, lat = frame.to_lonlat(x, y)
    x2, y2 = frame.to_map(lon, lat)
    assert np.max(np.hypot(x2 - x, y2 - y)) <= 0.01
    # a point given in lat/lon lands where the CRS says: its UTM northing sign follows the hemisphere
    px, py = frame.to_map(inside[1], inside[0])
    assert grid.contains(px, py), (px, py)
    back_lon, back_lat = frame.to_lonlat(px, py)
    assert abs(back_lat - inside[0]) < 1e-9 and abs(back_lon - inside[1]) < 1e-9


def test_a_real_dem_places_its_corners_where_the_tile_is(shared_dir):
    terrain = load_dem(str(shared_dir / "terrain/srtm3/N38W115.hgt"), 750.0)
    frame = MapFrame.of(terrain.grid)
    lon, lat = frame.to_lonlat(terrain.grid.width / 2, terrain.grid.height / 2)
    assert 38.0 < lat < 39.0 and -115.0 < lon < -114.0       # the tile spans 38-39 N, 114-115 W
    x, y = frame.to_map(lon, lat)
    assert abs(x - terrain.grid.width / 2) <= 0.01 and abs(y - terrain.grid.height / 2) <= 0.01


@pytest.mark.parametrize("entry, message", [
    (dict(lat=95.0, lon=10.0), "entry.lat: 95.0 is beyond +-90 degrees"),
    (dict(lat=38.3, lon=-190.0), "entry.lon: -190.0 is beyond +-180 degrees"),
    (dict(lat=38.3), "needs both lat and lon"),
    (dict(x=1.0, lat=38.3, lon=-114.8), "not both"),
    (dict(lat=-34.1, lon=13.2), "is outside the map"),
    (dict(x=-5.0, y=10.0), "is outside the map"),
    (dict(lat="north", lon=1.0), "expected degrees"),
    ({}, "needs a position"),
])
def test_a_position_that_cannot_be_placed_is_refused_with_its_entry_named(entry, message):
    grid = ZONES[0][0]
    with pytest.raises(GeoError, match=re.escape(message)) as err:
        position_of(entry, "entry", MapFrame.of(grid), grid)
    assert str(err.value).startswith("entry")


def test_lat_lon_on_synthetic_terrain_is_refused():
    grid = Grid(50, 50, 750.0)
    assert MapFrame.of(grid) is None
    with pytest.raises(GeoError, match="terrain is synthetic"):
        position_of(dict(lat=38.3, lon=-114.8), "targets[2]", None, grid)
    assert position_of(dict(x=100.0, y=200.0), "targets[2]", None, grid) == (100.0, 200.0)
