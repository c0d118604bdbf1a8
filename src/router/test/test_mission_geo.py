"""Missions in the world's coordinates: lat/lon positions (mixed with x/y) placed on the
planning grid by terrain_server.geo, GeoJSON missions, and the refusals naming the entry."""
import json
import pathlib

import numpy as np
import pytest
import yaml

from router.mission import MissionError, check_mission, load_mission, load_mission_doc
from terrain_server.geo import MapFrame
from terrain_server.grid import Grid

REPO = pathlib.Path(__file__).resolve().parents[3]
NEVADA = REPO / "config" / "missions" / "nevada.yaml"
# the planning grid of SRTM tile N38W115 at 750 m (what the terrain server builds of it)
GRID = Grid(145, 113, 750.0, crs="EPSG:32611", crs_origin_x=675403.7997325179, crs_origin_y=4210106.558114171)
SYNTHETIC = Grid(120, 120, 750.0)


def test_a_lat_lon_mission_is_placed_by_the_grids_frame():
    m = load_mission(NEVADA, GRID)
    doc = yaml.safe_load(NEVADA.read_text())
    frame = MapFrame.of(GRID)
    lon = [t["lon"] for t in doc["targets"]]
    lat = [t["lat"] for t in doc["targets"]]
    x, y = frame.to_map(np.array(lon), np.array(lat))
    assert np.allclose(m.targets, np.column_stack([x, y]), atol=1e-6)
    assert np.allclose(m.depot, frame.to_map(doc["depot"]["lon"], doc["depot"]["lat"]))
    assert m.threats[0]["lat"] == doc["threats"][0]["lat"]     # placed with the terrain's threats, later


def test_without_a_grid_a_lat_lon_mission_is_checked_but_not_placed(tmp_path):
    check_mission(NEVADA)
    doc = yaml.safe_load(NEVADA.read_text())
    doc["targets"][2]["lat"] = 91.0
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(MissionError, match=r"targets\[2\].lat: 91.0 is beyond"):
        check_mission(path)


def test_x_y_and_lat_lon_mix(tmp_path):
    doc = yaml.safe_load(NEVADA.read_text())
    doc["targets"][0] = {"x": 50000.0, "y": 50000.0}
    path = tmp_path / "mixed.yaml"
    path.write_text(yaml.safe_dump(doc))
    m = load_mission(path, GRID)
    assert tuple(m.targets[0]) == (50000.0, 50000.0) and len(m.targets) == len(doc["targets"])


def geojson_of(doc):
    """The nevada mission as a FeatureCollection, as a GIS would save it."""
    def point(e, **props):
        return {"type": "Feature", "properties": props,
                "geometry": {"type": "Point", "coordinates": [e["lon"], e["lat"]]}}
    features = [point(doc["depot"], role="depot")]
    features += [point(t, **{k: v for k, v in t.items() if k not in ("lat", "lon")}) for t in doc["targets"]]
    features += [point(t, role="threat", **{k: v for k, v in t.items() if k not in ("lat", "lon")})
                 for t in doc.get("threats", [])]
    settings = {k: v for k, v in doc.items() if k not in ("depot", "targets", "threats")}
    return {"type": "FeatureCollection", "properties": settings, "features": features}


def search_area(near, **props):
    """A search area feature where the feature `near` is."""
    return {"type": "Feature", "properties": dict(role="search_area", **props), "geometry": near["geometry"]}


def test_a_geojson_search_area_is_placed_like_a_target(tmp_path):
    doc = geojson_of(yaml.safe_load(NEVADA.read_text()))
    doc["features"].append(search_area(doc["features"][1], radius_m=800.0))
    path = tmp_path / "search.geojson"
    path.write_text(json.dumps(doc))
    m = load_mission(path, GRID)
    assert m.search_areas.shape == (1, 3) and m.search_areas[0, 2] == 800.0
    assert np.allclose(m.search_areas[0, :2], m.targets[0])


def test_a_geojson_mission_is_the_same_mission(tmp_path):
    doc = yaml.safe_load(NEVADA.read_text())
    path = tmp_path / "nevada.geojson"
    path.write_text(json.dumps(geojson_of(doc)))
    a, b = load_mission(NEVADA, GRID), load_mission(path, GRID)
    assert np.array_equal(a.targets, b.targets) and a.depot == b.depot
    assert a.threats == b.threats and a.subswarm_uavs == b.subswarm_uavs and a.weights == b.weights
    assert load_mission_doc(path)["simulation"] == doc["simulation"]


@pytest.mark.parametrize("edit, message", [
    (lambda g: g["features"][2]["geometry"].update(type="LineString"),
     r"features\[2\]: geometry must be a Point, got LineString"),
    (lambda g: g["features"][3]["geometry"].update(coordinates=[-114.4]),
     r"features\[3\]: coordinates must be \[longitude, latitude\]"),
    (lambda g: g["features"][1]["geometry"].update(coordinates=[-114.4, 91.0]),
     r"features\[1\].lat: 91.0 is beyond \+-90 degrees"),
    (lambda g: g["features"][1]["geometry"].update(coordinates=[-120.0, 38.4]),
     r"features\[1\]: lat 38.400000, lon -120.000000 .* is outside the map"),
    (lambda g: g["features"][1]["properties"].update(role="castle"), r"features\[1\]: properties.role: 'castle'"),
    (lambda g: g["features"][1]["properties"].update(colour="red"), r"features\[1\]: properties.colour: not a field"),
    (lambda g: g["features"].pop(0), "exactly one feature with properties.role depot, got 0"),
    (lambda g: g.update(type="Feature"), "must be a FeatureCollection"),
    (lambda g: g["features"].append(search_area(g["features"][1], radius_m=5e4)),
     r"features\[\d+\].radius_m: expected metres in \[0, adaptive.sensor_range_m"),
])
def test_a_bad_geojson_mission_names_the_feature(tmp_path, edit, message):
    doc = geojson_of(yaml.safe_load(NEVADA.read_text()))
    edit(doc)
    path = tmp_path / "bad.geojson"
    path.write_text(json.dumps(doc))
    with pytest.raises(MissionError, match=message) as err:
        load_mission(path, GRID)
    assert str(err.value).startswith(f"mission {path}")


@pytest.mark.parametrize("change, grid, message", [
    ({"lat": 38.4, "lon": -114.45}, SYNTHETIC, r"targets\[0\]: lat/lon given but the terrain is synthetic"),
    ({"lat": 98.4, "lon": -114.45}, GRID, r"targets\[0\].lat: 98.4 is beyond \+-90 degrees"),
    ({"lat": 40.5, "lon": -114.45}, GRID, r"targets\[0\]: lat 40.500000.* is outside the map"),
    ({"x": -10.0, "y": 500.0}, GRID, r"targets\[0\]: \(-10, 500\) m is outside the map"),
    ({"lat": 38.4, "lon": -114.45}, None, r"targets\[0\]: lat/lon given, but the mission is read without its terrain"),
    ({"x": 1.0, "lat": 38.4, "lon": -114.45}, GRID, r"targets\[0\]: give x/y .* not both"),
])
def test_a_position_that_cannot_be_placed_names_the_target(tmp_path, change, grid, message):
    doc = yaml.safe_load(NEVADA.read_text())
    doc["depot"] = {"x": 47000.0, "y": 43000.0}
    doc["targets"][0] = change
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(MissionError, match=message):
        load_mission(path, grid)


@pytest.mark.parametrize("area, message", [
    ({"x": -10.0, "y": 500.0, "radius_m": 300.0}, r"search_areas\[0\]: \(-10, 500\) m is outside the map"),
    ({"lat": 40.5, "lon": -114.45}, r"search_areas\[0\]: lat 40.500000.* is outside the map"),
])
def test_a_search_area_that_cannot_be_placed_is_named(tmp_path, area, message):
    doc = yaml.safe_load(NEVADA.read_text())
    doc["search_areas"] = [area]
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(MissionError, match=message):
        load_mission(path, GRID)
