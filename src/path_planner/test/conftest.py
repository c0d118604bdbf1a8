"""Fixtures of the planner's tests: a plateau field (thesis 5.1.1) and a rough terrain with a threat."""
import pytest

from path_planner.problem import Surface
from terrain_server.dem import plateau_test_points, synthetic_fractal, synthetic_plateaus
from terrain_server.layers import LayerParams, compute_layers
from terrain_server.threats import parse_threats


@pytest.fixture(scope="module")
def plateaus():
    terrain = synthetic_plateaus(60, 60, 750.0)
    layers = compute_layers(terrain, [], LayerParams(hideability_radius=3000.0))
    return Surface.from_layers(layers), plateau_test_points(terrain.grid)


@pytest.fixture(scope="module")
def rough():
    terrain = synthetic_fractal(60, 60, 750.0, 800.0, 200.0, seed=3)
    threats = parse_threats([dict(name="a", x=22000.0, y=25000.0, antenna_height=10.0, detect_radius=10000.0,
                                  kill_radius=5000.0, lethality=0.7)], terrain.grid)
    return Surface.from_layers(compute_layers(terrain, threats, LayerParams(hideability_radius=3000.0)))
