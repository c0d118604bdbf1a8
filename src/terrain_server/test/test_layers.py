"""Threat and hideability layers, their cache, and visibility queries."""
import time

import numpy as np
import pytest

from terrain_server.dem import synthetic_fractal
from terrain_server.errors import TerrainInputError
from terrain_server.layers import LayerParams, compute_layers, load_or_compute
from terrain_server.threats import parse_threats

THREATS = [
    dict(name="a", x=5000.0, y=5000.0, antenna_height=10.0, detect_radius=4000.0, kill_radius=2000.0, lethality=0.5),
    dict(name="b", x=15000.0, y=15000.0, antenna_height=10.0, detect_radius=6000.0, kill_radius=3000.0, lethality=1.0),
]


@pytest.fixture(scope="module")
def terrain():
    return synthetic_fractal(rows=40, cols=40, cell_size=500.0, relief=400.0, seed=2)


def test_layers_respect_ranges_and_weights(terrain):
    threats = parse_threats(THREATS, terrain.grid)
    layers = compute_layers(terrain, threats, LayerParams(clearance=50.0, hideability_radius=2500.0))
    # ranges are measured from the centre of the cell holding the radar
    cx, cy = terrain.grid.centre_of(*np.mgrid[0:40, 0:40])
    (ax, ay), (bx, by) = (terrain.grid.centre_of(*terrain.grid.cell_of(t.x, t.y)) for t in threats)
    far = (np.hypot(cx - ax, cy - ay) > 4000 + 1) & (np.hypot(cx - bx, cy - by) > 6000 + 1)
    assert np.all(layers.detect[far] == 0)
    assert layers.detect.max() <= 2
    assert set(np.unique(layers.kill)) <= {0.0, 0.5, 1.0, 1.5}
    assert np.all((layers.kill > 0) <= (layers.detect > 0))   # kill only where detected
    assert np.all(layers.masked_agl[layers.detect > 0] <= 50.0)
    assert layers.terrain.max() <= 80                           # disk of radius 5 cells has 81


def test_cache_round_trip_is_fast_and_keyed_by_every_input(terrain, tmp_path):
    threats = parse_threats(THREATS, terrain.grid)
    params = LayerParams(clearance=50.0, hideability_radius=2500.0)
    first = load_or_compute(terrain, threats, params, str(tmp_path))
    t0 = time.perf_counter()
    again = load_or_compute(terrain, threats, params, str(tmp_path))
    assert time.perf_counter() - t0 < 1.0
    assert again.content_hash == first.content_hash
    assert np.array_equal(again.terrain, first.terrain) and np.array_equal(again.kill, first.kill)
    other = load_or_compute(terrain, threats, LayerParams(clearance=80.0, hideability_radius=2500.0), str(tmp_path))
    assert other.content_hash != first.content_hash
    assert len(list(tmp_path.glob("layers_*.npz"))) == 2


def test_queries_and_their_errors(terrain):
    threats = parse_threats(THREATS, terrain.grid)
    layers = compute_layers(terrain, threats, LayerParams(clearance=50.0, hideability_radius=2500.0))
    points = layers.query_points([(5000.0, 5000.0), (19000.0, 1000.0)], 50.0)
    assert points["visible"][0] == ["a"]                 # the radar's own cell
    assert points["max_masked_agl"][0] == 0.0
    seg = layers.query_segments([(1000.0, 5000.0), (9000.0, 5000.0)], 50.0)
    assert 0 < seg["exposure_length"][0] <= 8000.0 + 1e-6
    with pytest.raises(TerrainInputError, match=r"points\[1\].*off the grid"):
        layers.query_points([(100.0, 100.0), (-5.0, 100.0)], 50.0)
    with pytest.raises(TerrainInputError, match="finite"):
        layers.query_points([(np.nan, 100.0)], 50.0)


@pytest.mark.parametrize("change, message", [
    (dict(x=-100.0), "outside the map"),
    (dict(detect_radius=0.0), "detect_radius: must be > 0"),
    (dict(kill_radius=-1.0), "kill_radius: must be > 0"),
    (dict(kill_radius=9000.0), "exceeds detect_radius"),
    (dict(lethality=1.5), "lethality"),
    (dict(antenna_height="tall"), "antenna_height: expected a number"),
])
def test_bad_threats_are_named(terrain, change, message):
    entry = dict(THREATS[0], **change)
    with pytest.raises(TerrainInputError, match=message) as info:
        parse_threats([entry], terrain.grid)
    assert "threats[0] (a)" in str(info.value)


def test_negative_clearance_is_rejected():
    with pytest.raises(TerrainInputError, match="clearance"):
        LayerParams(clearance=-1.0).validate()


def test_known_threats_sum_the_layers_again_without_a_viewshed(terrain):
    """A pop-up threat joins the planner's layers by summing its kept mask: the layers of a
    subset equal those computed for that subset alone, and all threats give the layers back."""
    threats = parse_threats(THREATS, terrain.grid)
    params = LayerParams(clearance=50.0, hideability_radius=2500.0)
    full = compute_layers(terrain, threats, params)
    alone = compute_layers(terrain, threats[1:], params)
    known = full.known([1])
    for name in ("detect", "kill", "masked_agl", "threat_masked_agl"):
        assert np.array_equal(getattr(known, name), getattr(alone, name)), name
    assert [t.name for t in known.threats] == ["b"] and known.content_hash != full.content_hash
    everything = full.known([0, 1])
    assert everything.content_hash == full.content_hash
    assert np.array_equal(everything.detect, full.detect) and np.array_equal(everything.kill, full.kill)
    assert not full.known([]).detect.any()


def test_an_avoided_threat_weighs_its_whole_widened_ring(terrain):
    threats = parse_threats(THREATS, terrain.grid)
    full = compute_layers(terrain, threats, LayerParams(clearance=50.0, hideability_radius=2500.0))
    avoided = full.known([0, 1], avoid=[1], avoid_weight=10.0, avoid_margin_m=500.0)
    cx, cy = terrain.grid.centre_of(*np.mgrid[0:40, 0:40])
    bx, by = terrain.grid.centre_of(*terrain.grid.cell_of(threats[1].x, threats[1].y))
    ring = np.hypot(cx - bx, cy - by) <= threats[1].kill_radius + 500.0
    assert np.all(avoided.kill[ring] >= 10.0 * threats[1].lethality - 1e-6)     # masked cells too
    assert np.array_equal(avoided.kill[~ring], full.known([0]).kill[~ring])
    assert avoided.content_hash != full.content_hash


def test_the_planned_layers_know_a_hidden_threat_only_when_told_and_then_avoid_it(terrain):
    from terrain_server.layers import POPUP_AVOID_WEIGHT
    entries = [dict(THREATS[0]), dict(THREATS[1], hidden=True)]
    full = compute_layers(terrain, parse_threats(entries, terrain.grid), LayerParams(clearance=50.0,
                                                                                     hideability_radius=2500.0))
    assert full.visible_threats() == [0]
    take_off = full.planned(full.visible_threats())
    assert np.array_equal(take_off.kill, full.known([0]).kill) and np.array_equal(take_off.detect, full.known([0]).detect)
    revealed = full.planned([0, 1], avoid_margin_m=300.0)
    wanted = full.known([0, 1], avoid=[1], avoid_weight=POPUP_AVOID_WEIGHT, avoid_margin_m=300.0)
    assert np.array_equal(revealed.kill, wanted.kill) and revealed.content_hash == wanted.content_hash
