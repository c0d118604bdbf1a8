"""Predicted against flown, each by one rule: a route's figures on the planner's layers and
its reference's duration, and a sub-swarm's tracks measured the same way."""
import numpy as np
import pytest

from path_planner.problem import Surface, Weights
from router.predicted import FIELDS, errors, flown, polyline_measures, predicted
from uav_agent.formation import Formation
from uav_agent.swarm import build_swarm

CELL = 100.0
DEPOT = (1000.0, 1000.0)
ROUTE = np.array([DEPOT, (6000.0, 1000.0), (6000.0, 5000.0), DEPOT])


@pytest.fixture(scope="module")
def surface():
    n = 80
    elevation = np.zeros((n, n))
    elevation[:, 40:] = 50.0                       # a 50 m step up at x = 4 km
    hide = np.ones((n, n))
    return Surface(elevation, np.zeros((n, n)), np.zeros((n, n)), hide, cell_size=CELL)


def test_a_routes_single_vehicle_prediction_is_its_polylines_measures_and_its_references_time(surface):
    setup = build_swarm(Formation(NumInitUavs=4), [ROUTE], sizes=[4], fly_over=[[False, True, True, False]])
    got = predicted(surface, Weights(), setup, [ROUTE], [[False, True, True, False]], DEPOT, rule="polyline")[0]
    straight = float(np.hypot(*np.diff(ROUTE, axis=0).T).sum())
    assert set(got) == set(FIELDS)
    assert got["length_m"] == pytest.approx(straight, rel=0.01)
    assert got["climb"] == pytest.approx(50.0)                       # up the step once, down is free
    assert got["hideability"] > 0 and got["detect"] == got["kill"] == 0.0
    assert got["cost"] == pytest.approx(got["length_m"] + got["climb"] + got["hideability"])
    # the reference turns its corners on the formation's radius, shorter than the polyline's
    assert 0.7 * straight / setup.formation.uavSpeed < got["duration_s"] < straight / setup.formation.uavSpeed


def test_a_routes_formation_prediction_is_its_swath_flown_by_the_reference(surface):
    over = [[False, True, True, False]]
    setup = build_swarm(Formation(NumInitUavs=4), [ROUTE], sizes=[4], fly_over=over)
    swath = predicted(surface, Weights(), setup, [ROUTE], over, DEPOT)[0]
    polyline = predicted(surface, Weights(), setup, [ROUTE], over, DEPOT, rule="polyline")[0]
    assert swath["duration_s"] == polyline["duration_s"]             # one reference flight for both
    assert swath["climb"] == pytest.approx(50.0)                     # every slot climbs the step once
    # the formation starts behind the depot and rounds its corners: not the polyline's metres
    assert swath["length_m"] != pytest.approx(polyline["length_m"], rel=1e-3)
    assert 0.8 * polyline["length_m"] < swath["length_m"] < 1.2 * polyline["length_m"]
    with pytest.raises(ValueError, match="prediction rule 'straight'"):
        predicted(surface, Weights(), setup, [ROUTE], over, DEPOT, rule="straight")


def test_tracks_on_the_route_fly_what_it_predicts(surface):
    # two UAVs flying the polyline itself, sampled every 10 m, then landed
    legs = [np.linspace(a, b, int(np.hypot(*(b - a)) / 10.0) + 1)[:-1] for a, b in zip(ROUTE[:-1], ROUTE[1:])]
    track = np.vstack(legs + [ROUTE[-1:]])
    T = len(track)
    xy = np.stack([track, track], axis=1)
    alive = np.ones((T, 2), dtype=bool)
    flew = flown(surface, Weights(), np.arange(T), xy, alive, np.array([0, 0]), 0.5)[0]
    plan = dict(zip(FIELDS, (*polyline_measures(surface, ROUTE), 0.0, T * 0.5)))
    plan["cost"] = plan["length_m"] + plan["climb"] + plan["hideability"]
    error = errors(plan, flew)
    assert abs(error["length_m"]) < 1.0 and error["climb"] == pytest.approx(0.0)
    assert abs(error["cost"]) < 3.0 and error["duration_s"] == pytest.approx(0.0)
    assert error["detect"] is None                                       # nothing predicted
