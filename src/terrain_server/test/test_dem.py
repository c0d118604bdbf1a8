"""Real DEMs through rasterio: SRTM .hgt, DTED .dt1, GeoTIFF; and bad files."""
import numpy as np
import pytest

from terrain_server.dem import FEET, load_dem, synthetic_fractal, synthetic_plateaus, write_geotiff
from terrain_server.errors import TerrainInputError


def test_srtm_tile_is_reprojected_to_utm_and_its_voids_filled(shared_dir):
    terrain = load_dem(str(shared_dir / "terrain/srtm3/N38W115.hgt"), 750.0)
    g = terrain.grid
    assert g.crs == "EPSG:32611"
    assert 130 <= g.rows <= 150 and 100 <= g.cols <= 125       # ~111 km x ~87 km
    assert np.isfinite(terrain.elevation).all()
    assert 1400 < terrain.elevation.min() and terrain.elevation.max() < 4000
    assert any("132 cells filled" in note for note in terrain.notes)


def test_dted_tile_is_read(shared_dir):
    terrain = load_dem(str(shared_dir / "terrain/dted/w122/n36.dt1"), 1000.0)
    assert terrain.grid.crs == "EPSG:32610"
    assert terrain.elevation.max() > 1000          # Santa Lucia range
    assert any("DTED" in note for note in terrain.notes)


def test_geotiff_written_by_us_reads_back_identically(tmp_path):
    source = synthetic_fractal(rows=40, cols=30, cell_size=90.0, seed=3)
    from dataclasses import replace
    source.grid = replace(source.grid, crs="EPSG:32611", crs_origin_x=600000.0, crs_origin_y=4200000.0)
    path = tmp_path / "t.tif"
    write_geotiff(str(path), source)
    back = load_dem(str(path), 90.0)
    assert back.grid.rows == 40 and back.grid.cols == 30
    assert back.grid.crs_origin_x == pytest.approx(600000.0)
    assert np.allclose(back.elevation, source.elevation, atol=1e-3)


def test_missing_file_names_the_parameter(tmp_path):
    with pytest.raises(TerrainInputError, match="dem_path: no such file"):
        load_dem(str(tmp_path / "nope.hgt"), 750.0)


def test_unreadable_file_is_reported(tmp_path):
    bad = tmp_path / "garbage.tif"
    bad.write_bytes(b"this is not a raster")
    with pytest.raises(TerrainInputError, match="not a raster GDAL can read"):
        load_dem(str(bad), 750.0)


def test_dem_without_crs_is_rejected(tmp_path):
    import rasterio
    path = tmp_path / "nocrs.tif"
    with rasterio.open(path, "w", driver="GTiff", width=8, height=8, count=1, dtype="float32") as dst:
        dst.write(np.zeros((8, 8), np.float32), 1)
    with pytest.raises(TerrainInputError, match="no coordinate reference system"):
        load_dem(str(path), 90.0)


def test_bad_cell_size():
    with pytest.raises(TerrainInputError, match="cell_size"):
        load_dem("/dev/null", -5.0)


def test_synthetic_terrains_are_seeded():
    a = synthetic_fractal(rows=32, cols=32, seed=5)
    b = synthetic_fractal(rows=32, cols=32, seed=5)
    c = synthetic_fractal(rows=32, cols=32, seed=6)
    assert np.array_equal(a.elevation, b.elevation) and a.source_hash == b.source_hash
    assert not np.array_equal(a.elevation, c.elevation)
    p = synthetic_plateaus(60, 60, 750.0)
    assert set(np.unique(p.elevation)) == {np.float32(100 * FEET), np.float32(1100 * FEET)}
