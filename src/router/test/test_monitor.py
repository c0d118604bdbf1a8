"""The monitor's rules on a small swarm over flat ground: each event at the first checkpoint
its rule allows, from the plan's references and which UAVs fly, and attrition drawn the same
for the same seed."""
import math

import numpy as np
import pytest

from router.mission import Event
from router.monitor import LETHALITY_EXPOSURE_S, Monitor, World, survival_odds
from terrain_server.grid import Grid
from terrain_server.threats import Threat
from uav_agent.batch import checkpoint_steps
from uav_agent.formation import Formation
from uav_agent.swarm import build_swarm

ROUTE = [(0.0, 0.0), (0.0, 6000.0), (3000.0, 6000.0), (0.0, 0.0)]


@pytest.fixture(scope="module")
def setup():
    return build_swarm(Formation(NumInitUavs=10), [np.array(ROUTE), np.array(ROUTE)], sizes=[6, 4])


def world(**kw):
    grid = Grid(200, 200, 100.0, -5000.0, -5000.0)
    threats = kw.pop("threats", [])
    masked = np.zeros((len(threats), grid.rows, grid.cols), np.float32)    # every cell seen from the ground up
    base = dict(targets_xy=np.array([[0.0, 3000.0], [400.0, 4500.0], [9000.0, -4000.0]]),
                hidden_targets=np.array([False, True, True]), target_radius_m=150.0, sensor_range_m=500.0,
                threats=threats, hidden_threats=np.array(kw.pop("hidden_threats", [False] * len(threats)), dtype=bool),
                threat_masked_agl=masked, grid=grid, altitude_agl=60.0)
    base.update(kw)
    return World(**base)


def run(monitor, setup, until_s, flying=None, serving=None):
    period = checkpoint_steps(setup.formation)
    flying = np.ones(setup.num_uavs, dtype=bool) if flying is None else flying.copy()
    out = []
    for tick in range(period, int(until_s / setup.formation.simTimeInterval) + 1, period):
        happened = monitor.check(tick, setup, flying, serving or {0: [0]})
        for h in happened:
            flying[list(h.uavs)] = False
        out += happened
    return out


def test_reached_and_found_at_the_checkpoint_after_the_pass(setup):
    dt = setup.formation.simTimeInterval
    period = checkpoint_steps(setup.formation)
    monitor = Monitor(world(), period, dt)
    happened = run(monitor, setup, 400.0)
    reached = [h for h in happened if h.kind == "reached"]
    found = [h for h in happened if h.kind == "target_found"]
    assert [(h.target, h.subswarm) for h in reached] == [(0, 0)]
    assert [h.target for h in found] == [1]                         # target 2 is far from every route
    ref = setup.refs[0, :setup.ref_len[0]]
    first = int(np.argmax(np.hypot(ref[:, 0] - 0.0, ref[:, 1] - 3000.0) <= 150.0))
    assert reached[0].tick == (first // period + 1) * period
    assert monitor.known_targets == {0, 1}


def test_a_search_area_is_searched_when_a_reference_passes_within_sensor_range_less_its_radius(setup):
    # ROUTE passes (0, 6000) and (3000, 6000): the first area's centre is 300 m off the leg,
    # within 500 - 150 m; the second's 300 m too, but its radius leaves only 100 m
    areas = np.array([[1500.0, 6300.0, 150.0], [-300.0, 2000.0, 400.0]])
    monitor = Monitor(world(search_areas=areas), checkpoint_steps(setup.formation), setup.formation.simTimeInterval)
    searched = [h for h in run(monitor, setup, 800.0) if h.kind == "area_searched"]
    assert [(h.area, h.subswarm) for h in searched] == [(0, 0)] and list(monitor.searched) == [0]


def test_a_lost_subswarm_senses_nothing(setup):
    monitor = Monitor(world(), checkpoint_steps(setup.formation), setup.formation.simTimeInterval)
    flying = setup.layout.subswarm != 0
    assert not [h for h in run(monitor, setup, 400.0, flying) if h.subswarm == 0]


def test_a_hidden_threat_reveals_itself_inside_its_detect_radius(setup):
    threat = Threat("popup", 1500.0, 6000.0, 10.0, 1000.0, 500.0, 0.5)
    monitor = Monitor(world(threats=[threat], hidden_threats=[True]), checkpoint_steps(setup.formation),
                      setup.formation.simTimeInterval)
    revealed = [h for h in run(monitor, setup, 600.0) if h.kind == "threat_revealed"]
    assert [(h.threat, h.subswarm) for h in revealed] == [(0, 0)]
    assert monitor.known_threats == {0}


def test_scripted_losses_fire_once_at_their_checkpoint(setup):
    events = [Event("lose_subswarm", at_s=95.0, subswarm=1), Event("lose_uavs", after_target=0, uavs=(0, 2))]
    period = checkpoint_steps(setup.formation)
    monitor = Monitor(world(events=events), period, setup.formation.simTimeInterval)
    lost = [h for h in run(monitor, setup, 400.0) if h.kind == "lost"]
    assert lost[0].tick == 4 * period and lost[0].subswarm == 1 and lost[0].uavs == (6, 7, 8, 9)
    reached = monitor.reached[0][1]
    assert (lost[1].tick, lost[1].uavs) == (reached, (0, 2))
    assert len(lost) == 2


def test_attrition_follows_the_exposure_and_the_seed(setup):
    sure = Threat("sure", 0.0, 3000.0, 10.0, 2500.0, 2000.0, 1.0)      # lethality 1: any exposure kills
    none = Threat("none", 0.0, 3000.0, 10.0, 2500.0, 2000.0, 0.0)
    dt, period = setup.formation.simTimeInterval, checkpoint_steps(setup.formation)
    shot = [h for h in run(Monitor(world(threats=[sure], attrition=True), period, dt), setup, 200.0)
            if h.kind == "shot_down"]
    assert sorted(u for h in shot for u in h.uavs) == list(range(setup.num_uavs))
    assert not [h for h in run(Monitor(world(threats=[none], attrition=True), period, dt), setup, 200.0)
                if h.kind == "shot_down"]
    half = Threat("half", 0.0, 3000.0, 10.0, 2500.0, 2000.0, 0.5)
    a = run(Monitor(world(threats=[half], attrition=True, seed=3), period, dt), setup, 200.0)
    b = run(Monitor(world(threats=[half], attrition=True, seed=3), period, dt), setup, 200.0)
    assert [(h.tick, h.uavs) for h in a] == [(h.tick, h.uavs) for h in b]
    assert math.isclose(LETHALITY_EXPOSURE_S, 60.0)


def test_survival_along_a_reference_is_the_attrition_rule_odds(setup):
    half = Threat("half", 0.0, 3000.0, 10.0, 2500.0, 2000.0, 0.5)
    far = Threat("far", 0.0, -3000.0, 10.0, 2500.0, 2000.0, 1.0)     # not passed by the track
    monitor = Monitor(world(threats=[half, far], attrition=True), checkpoint_steps(setup.formation), 1.0)
    track = np.column_stack([np.zeros(61), np.linspace(0.0, 6000.0, 61)])      # 100 m a tick, one tick a second
    odds = monitor.survival_along(track, [0, 1])
    inside = np.hypot(track[:, 0], track[:, 1] - 3000.0) <= 2000.0
    assert np.all(odds[:np.argmax(inside)] == 1.0) and np.all(np.diff(odds) <= 0.0)
    assert math.isclose(odds[-1], survival_odds(0.5, inside.sum() * 1.0))
    assert math.isclose(survival_odds(0.5, LETHALITY_EXPOSURE_S), 0.5)
    assert np.all(monitor.survival_along(track, [1]) == 1.0)
