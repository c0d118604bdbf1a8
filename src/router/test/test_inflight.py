"""The router in flight (router.inflight) without ROS: a checkpoint's losses and the plan
revision they call for, search areas flown over with what the targets leave, re-planning
switched off, the layers a plan has per set of known threats (a pop-up threat's ring
avoided), and the formation's avoid margin."""
import math
from types import SimpleNamespace

import numpy as np
import pytest
from two_subswarms import DEPOT, GRID, TARGETS, flat_paths, two_subswarms

from router.inflight import InFlight, KnownSurfaces, avoid_margin, crosses, half_width, mission_layout
from router.monitor import Monitor, World
from terrain_server.dem import synthetic_fractal
from terrain_server.layers import POPUP_AVOID_WEIGHT, LayerParams, compute_layers
from terrain_server.threats import Threat
from uav_agent.batch import checkpoint_steps
from uav_agent.formation import Formation


@pytest.fixture(scope="module")
def setup():
    return two_subswarms()


@pytest.fixture(scope="module")
def paths():
    return flat_paths()


NO_AREAS = np.zeros((0, 3))


def inflight(setup, paths, replanning=True, search_areas=NO_AREAS, endurance_s=math.inf,
             serving=((0, [0]), (1, [1]))):
    mission = SimpleNamespace(targets=TARGETS, demand=np.array([0, 1, 1, 1]), value=np.array([1.0, 1.0, 2.0]),
                              capacity=3, endurance_s=endurance_s, depot=DEPOT)
    world = World(TARGETS, np.zeros(3, dtype=bool), 150.0, 500.0, [], np.zeros(0, dtype=bool),
                  np.zeros((0, GRID.rows, GRID.cols), np.float32), GRID, 60.0, search_areas=search_areas)
    monitor = Monitor(world, checkpoint_steps(setup.formation), setup.formation.simTimeInterval)
    return InFlight(mission, monitor, dict(serving), lambda known: paths.paths, GRID.cell_size,
                    replanning=replanning)


def test_a_subswarm_gone_is_re_planned_over_the_one_still_flying(setup, paths):
    router = inflight(setup, paths)
    tick = 2 * checkpoint_steps(setup.formation)
    flying = setup.layout.subswarm == 0                    # sub-swarm 1 lost (its host killed)
    decision = router.decide(tick, flying, setup, declared=list(np.flatnonzero(~flying)))
    revision = decision.revision
    assert revision is not None and revision.tick == tick and revision.cause == "subswarm_gone"
    assert revision.gone == (1,) and [r.subswarm for r in revision.routes] == [0]
    assert set(router.serving[0]) >= {1, 2} and router.lost_by == {"host": 4}    # the survivor takes the rest
    assert router.decide(tick + checkpoint_steps(setup.formation), flying, setup).revision is None   # nothing new


def test_search_areas_are_flown_over_from_the_first_checkpoint_with_what_the_targets_leave(setup, paths):
    area = np.array([[-3000.0, 1000.0, 200.0]])
    period = checkpoint_steps(setup.formation)
    flying = np.ones(setup.num_uavs, dtype=bool)
    assert inflight(setup, paths).decide(period, flying, setup).revision is None     # no areas: nothing to do
    router = inflight(setup, paths, search_areas=area)
    revision = router.decide(period, flying, setup).revision
    assert revision is not None and revision.cause == "search"
    searching = [s for s in (0, 1) if -1 in router.ahead(s)]
    assert len(searching) == 1                           # one sub-swarm flies over the area's centre
    s = searching[0]
    assert sorted(t for r in router.serving.values() for t in r) == [0, 1, 2]   # every target still served
    route = next(r for r in revision.routes if r.subswarm == s)
    over = route.waypoints[route.fly_over]
    assert np.min(np.hypot(*(over - area[0, :2]).T)) < 1e-6                 # its centre, exactly
    assert len(over) == len(router.ahead(s)) and router.serving[s] == [t for t in router.ahead(s) if t >= 0]
    assert router.decide(2 * period, flying, setup).revision is None            # searched for once, not again


def test_a_search_area_never_displaces_a_target(setup, paths):
    # endurance for the targets only: a far area is left out, the targets kept
    far = np.array([[-4500.0, -4500.0, 200.0]])
    period = checkpoint_steps(setup.formation)
    flying = np.ones(setup.num_uavs, dtype=bool)
    router = inflight(setup, paths, search_areas=far, endurance_s=600.0, serving=((0, [0, 2]), (1, [1])))
    decision = router.decide(period, flying, setup)
    assert sorted(t for r in router.serving.values() for t in r) == [0, 1, 2] and router.dropped == {}
    assert all(-1 not in router.ahead(s) for s in (0, 1))
    assert decision.revision is None or decision.revision.cause == "search"


def test_without_re_planning_the_losses_are_counted_and_the_plan_stays(setup, paths):
    router = inflight(setup, paths, replanning=False)
    flying = setup.layout.subswarm == 0
    decision = router.decide(checkpoint_steps(setup.formation), flying, setup, declared=[6, 7, 8, 9])
    assert decision.revision is None and router.revisions == [] and router.lost_by == {"host": 4}
    assert router.serving == {0: [0], 1: []} and router.gone == {1}    # the lost sub-swarm serves nothing more


def test_a_plan_knows_a_pop_up_threat_only_once_revealed_and_then_avoids_its_ring():
    terrain = synthetic_fractal(rows=40, cols=40, cell_size=500.0, relief=300.0, seed=2)
    threats = [Threat("known", 5000.0, 5000.0, 10.0, 4000.0, 2000.0, 0.5),
               Threat("popup", 15000.0, 15000.0, 10.0, 6000.0, 3000.0, 1.0, hidden=True)]
    layers = compute_layers(terrain, threats, LayerParams(clearance=50.0, hideability_radius=2500.0))
    surfaces = KnownSurfaces(layers, 400.0)
    take_off = surfaces(layers.visible_threats())
    assert surfaces.revealed([0]) == () and surfaces.revealed([1, 0]) == (1,)
    assert np.array_equal(take_off.kill, layers.known([0]).kill.astype(np.float64))
    revealed = surfaces([0, 1])
    assert surfaces([1, 0]) is revealed                    # one surface per set of known threats
    assert revealed.kill.max() >= POPUP_AVOID_WEIGHT * 1.0 - 1e-6
    legs = surfaces.exposure([0, 1])(np.array([[1000.0, 15000.0], [19000.0, 15000.0]]))
    assert legs[0, 1] > 3000.0 and surfaces.exposure([0])(np.array([[1000.0, 15000.0], [19000.0, 15000.0]]))[
        0, 1] == 0.0                                       # the leg through the pop-up's ring, unknown then
    assert crosses(np.array([[1000.0, 15000.0], [19000.0, 15000.0]]), [threats[1]])
    assert not crosses(np.array([[1000.0, 1000.0], [1000.0, 2000.0]]), [threats[1]])


def test_the_avoid_margin_is_the_widest_formations_half_width_and_a_cell():
    layout = mission_layout(Formation(NumInitUavs=30), [20, 10], DEPOT)
    widest = max(half_width(layout, 0), half_width(layout, 1))
    assert half_width(layout, 0) > half_width(layout, 1) > 0
    assert avoid_margin(layout, 250.0) == pytest.approx(widest + 250.0)
