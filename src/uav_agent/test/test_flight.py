"""The fixed-wing flight model, the slot rules, the plan's reference tables and
deconfliction, and the formation measures."""
import math

import numpy as np
import pytest

from uav_agent import model as m
from uav_agent.batch import run_batch
from uav_agent.formation import Formation, SwarmInputError, formation_from_dict
from uav_agent.metrics import formation_metrics
from uav_agent.reference import turn_limits
from uav_agent.scenarios import thesis_routes
from uav_agent.swarm import build_swarm

NO_NB = np.zeros((13, 3))
ROUTE = np.array([[0.0, 0.0, 0.0], [50000.0, 0.0, 0.0]])


def fixed_wing_state(heading=0.0, airspeed=30.0, bank=0.0):
    s = np.zeros(m.STATE_SIZE)
    s[m.Z] = 150.0
    s[m.HEADING] = s[m.REF_HEADING] = heading
    s[m.AIRSPEED] = s[m.SPEED] = airspeed
    s[m.BANK] = bank
    s[m.WAYPOINT] = 1
    return s


def fly(state, params, vx, vy, ticks=1, turn_ff=0.0):
    out = np.empty(m.STATE_SIZE)
    for tick in range(ticks):
        m.fly_fixed_wing(state, vx, vy, turn_ff, 0.0, tick, params, np.zeros((1, 1)), out)
        state, out = out.copy(), state
    return state


def test_bank_follows_the_roll_rate_limit_up_to_the_bank_limit_and_turns_coordinated():
    f = Formation()
    p = f.params()
    s = fixed_wing_state()
    one = fly(s, p, 0.0, 30.0)                      # a command 90 degrees to the left
    assert one[m.BANK] == pytest.approx(math.radians(f.maxRollRate) * f.simTimeInterval)
    banks = []
    for _ in range(20):
        s2 = fly(s, p, -30.0 * math.sin(s[m.HEADING] - 2.0), 30.0 * math.cos(s[m.HEADING] - 2.0))
        turn = m.wrap_angle(s2[m.HEADING] - s[m.HEADING]) / f.simTimeInterval
        mean_bank = 0.5 * (s[m.BANK] + s2[m.BANK])
        v = 0.5 * (s[m.AIRSPEED] + s2[m.AIRSPEED])
        assert turn == pytest.approx(m.GRAVITY * math.tan(mean_bank) / v, rel=1e-9)
        banks.append(abs(s2[m.BANK]))
        s = s2
    assert max(banks) == pytest.approx(math.radians(f.maxBank))


def test_airspeed_changes_within_the_acceleration_limit_and_the_envelope():
    f = Formation()
    p = f.params()
    s = fly(fixed_wing_state(), p, 100.0, 0.0)
    assert s[m.AIRSPEED] == pytest.approx(30.0 + f.maxAccel * f.simTimeInterval)
    s = fly(fixed_wing_state(), p, 100.0, 0.0, ticks=40)
    assert s[m.AIRSPEED] == pytest.approx(f.maxSpeed)
    s = fly(fixed_wing_state(), p, 1.0, 0.0, ticks=40)
    assert s[m.AIRSPEED] == pytest.approx(f.airspeed_range()[0])
    assert f.airspeed_range()[0] >= 1.2 * f.stallSpeed


def test_ground_track_is_air_velocity_plus_wind():
    f = Formation(windEast=0.0, windNorth=6.0)
    p = f.params()
    s = fixed_wing_state()
    out = fly(s, p, 30.0, 6.0)                      # ask for the wind's drift: no correction
    assert out[m.VY] == pytest.approx(6.0)
    assert out[m.Y] - s[m.Y] == pytest.approx(6.0 * f.simTimeInterval)
    assert math.hypot(out[m.VX], out[m.VY]) == pytest.approx(out[m.SPEED])


def test_gusts_are_seeded_and_of_the_set_strength():
    f = Formation(gustAmplitude=2.0, gustSeed=3)
    p, q = f.params(), Formation(gustAmplitude=2.0, gustSeed=3).params()
    assert np.array_equal(p, q)
    samples = np.array([m.wind(p, x, y, t) for x, y, t in
                        np.random.default_rng(0).uniform(0, 20000, (4000, 3))])
    assert np.std(samples[:, 0]) == pytest.approx(2.0, rel=0.35)
    assert not np.array_equal(p, Formation(gustAmplitude=2.0, gustSeed=4).params())


def test_climb_respects_climb_rate_and_flight_path_angle():
    f = Formation(maxClimbRate=10.0, maxFlightPathAngle=10.0)
    p = f.params()
    s = fixed_wing_state()
    s[m.Z] = -500.0                                   # far below the set height
    out = fly(s, p, 30.0, 0.0)
    assert out[m.VZ] == pytest.approx(min(10.0, out[m.AIRSPEED] * math.sin(math.radians(10.0)))
                                      , rel=0.05)
    assert out[m.CLIMB] <= math.radians(10.0) + 1e-9


def test_thesis_rules_stay_selectable_and_bad_names_are_refused():
    with pytest.raises(SwarmInputError, match="rules"):
        formation_from_dict({"rules": "boids"})
    with pytest.raises(SwarmInputError, match="flight_model"):
        formation_from_dict({"flight_model": "helicopter"})
    with pytest.raises(SwarmInputError, match="windEast"):
        formation_from_dict({"windEast": 30.0})
    assert Formation(rules="thesis").params()[m.P_RULES] == m.RULES_THESIS


def test_turn_limits_keep_every_slot_inside_the_envelope():
    fore = np.array([-40.0, 0.0, 40.0, 0.0])
    lane = np.array([0.0, 100.0, 0.0, -100.0])
    kappa, rate = turn_limits(fore, lane, 30.0, 20.0, 38.0, math.radians(40.0), 2.0)
    speeds = 30.0 * np.hypot(1 - lane * kappa, fore * kappa)
    assert speeds.max() <= 38.0 + 1e-6 and speeds.min() >= 20.0 - 1e-6
    assert speeds.max() > 37.0 or speeds.min() < 21.0      # and the limit is used
    assert rate * 30.0 ** 2 * np.hypot(fore, lane).max() == pytest.approx(1.0)


def small_swarm(**kw):
    f = Formation(NumInitUavs=40, swarmHeight=3, **kw)
    return build_swarm(f, thesis_routes(trunk_m=500.0, leg_m=1500.0, legs=4))


def test_slot_rules_hold_the_formation_through_turns_and_everyone_gets_home():
    setup = small_swarm()
    result = run_batch(setup, 900.0)
    ticks, position, _, alive, _ = result.track.arrays()
    fm = formation_metrics(ticks, position, alive, setup.subswarm, setup.layout.body,
                           setup.params, 0.5)
    s = fm.summary()
    assert s["min_separation_b"] >= 0.5 and s["near_miss_pairs"] == 0
    assert s["min_separation_between_b"] >= 0.5 and s["near_miss_pairs_between"] == 0
    assert s["velocity_correlation_min"] >= 0.9
    assert s["largest_cluster_fraction_min"] == 1.0
    assert s["slot_error_p95_b"] <= 0.25
    assert np.all(result.states[:, m.STATUS] == m.STATUS_FINISHED)


def test_thesis_rules_measured_by_the_same_metrics_come_apart():
    # the same metrics can fail: the thesis' rules shear the formation in its turns
    setup = small_swarm(rules="thesis", flight_model="thesis")
    result = run_batch(setup, 400.0)
    ticks, position, _, alive, _ = result.track.arrays()
    fm = formation_metrics(ticks, position, alive, setup.subswarm, setup.layout.body,
                           setup.params, 0.5)
    assert fm.summary()["slot_error_p95_b"] > 0.25


def test_head_on_sub_swarms_are_put_in_different_altitude_bands():
    f = Formation(NumInitUavs=20, percentPath=(50.0, 50.0))
    depot = (0.0, 0.0)
    routes = [[depot, (4000.0, 0.0), (4000.0, 3000.0), depot],
              [depot, (-4000.0, 0.0), (-4000.0, -3000.0), depot]]
    setup = build_swarm(f, routes)
    assert setup.conflicts and setup.band_levels == [0, 1]
    assert setup.refs[1, 0, m.R_BAND] > 0.9 * f.b     # starts in its band: it meets 0 at once
    result = run_batch(setup, 1200.0)
    ticks, position, _, alive, _ = result.track.arrays()
    fm = formation_metrics(ticks, position, alive, setup.subswarm, setup.layout.body,
                           setup.params, 0.5)
    assert fm.summary()["min_separation_between_b"] >= 0.5
    band = setup.refs[1, : setup.ref_len[1], m.R_BAND]
    assert band[len(band) // 2] == 0.0                 # back at the set height away from the depot


def test_the_formation_centre_flies_over_a_target_waypoint_it_would_otherwise_round():
    f = Formation(NumInitUavs=40, percentPath=(100.0,))
    route = [(0.0, 0.0), (6000.0, 0.0), (9000.0, 2500.0), (14000.0, 2500.0)]    # gentle 40 deg turns

    def closest(fly_over):
        setup = build_swarm(f, [route], fly_over=fly_over)
        ref = setup.refs[0, : setup.ref_len[0]]
        return float(np.hypot(ref[:, m.R_X] - 6000.0, ref[:, m.R_Y]).min())
    rounded = closest(None)
    over = closest([[False, True, False, False]])
    assert rounded > 25.0 and over < 7.0, (rounded, over)     # a tick is 12.5 m of flight
    with pytest.raises(SwarmInputError, match="3 waypoint flags for 4 waypoints"):
        build_swarm(f, [route], fly_over=[[False, True, False]])


def test_formation_metrics_of_a_perfect_and_a_sheared_formation():
    f = Formation(NumInitUavs=30, swarmHeight=1, percentPath=(100.0,))
    setup = build_swarm(f, [[(0, 0), (10000, 0)]])
    p0 = setup.states[:, :3]
    step = np.array([15.0, 0.0, 0.0])
    position = np.stack([p0 + k * step for k in range(4)])
    alive = np.ones((4, 30), bool)
    perfect = formation_metrics(np.arange(4), position, alive, setup.subswarm, setup.layout.body,
                                setup.params, 0.5).summary()
    assert perfect["slot_error_p95_b"] == pytest.approx(0.0, abs=1e-9)
    assert perfect["velocity_correlation_min"] == pytest.approx(1.0)
    assert perfect["largest_cluster_fraction_min"] == 1.0
    assert perfect["near_miss_pairs"] == 0
    assert perfect["min_separation_b"] == pytest.approx(math.sqrt(0.5), rel=1e-6)
    sheared = position.copy()
    sheared[2:, :5, 1] += 2 * f.b                     # five members drift two b sideways
    sheared[3, 5:10] += 20 * f.b                      # five more leave
    sheared[3, 10, :2] = sheared[3, 11, :2] + 0.1     # and two nearly touch
    s = formation_metrics(np.arange(4), sheared, alive, setup.subswarm, setup.layout.body,
                          setup.params, 0.5).summary()
    assert s["slot_error_p95_b"] > 0.5
    assert s["largest_cluster_fraction_min"] < 1.0
    assert s["near_miss_pairs"] >= 1 and s["min_separation_b"] < 0.5
    assert s["velocity_correlation_min"] < 0.99


def test_a_bad_formation_file_is_named_in_the_error(tmp_path):
    from uav_agent.formation import load_formation
    with pytest.raises(SwarmInputError, match="no_such.yaml"):
        load_formation(str(tmp_path / "no_such.yaml"))
    flat = tmp_path / "flat.yaml"
    flat.write_text("NumInitUavs: 10\n")
    with pytest.raises(SwarmInputError, match="flat.yaml.*ros__parameters"):
        load_formation(str(flat))
    broken = tmp_path / "broken.yaml"
    broken.write_text("/**: {ros__parameters: [\n")
    with pytest.raises(SwarmInputError, match="broken.yaml.*not valid YAML"):
        load_formation(str(broken))
