"""The behaviour model: neighbourhood of table 3.1, rules, limits, terrain following, routes."""
import math
import os

import numpy as np
import pytest

from uav_agent import model as m
from uav_agent.formation import Formation, SwarmInputError, formation_from_dict, layout
from uav_agent.metrics import swarm_metrics
from uav_agent.swarm import build_swarm, oracle_neighbours

B = Formation().b
THESIS = dict(rules="thesis", flight_model="thesis")


def lattice_states(formation, n):
    lay = layout(formation, [n])
    states = np.zeros((n, m.STATE_SIZE))
    states[:, 0] = lay.body[:, 0]          # heading 0: forward = +x, left = +y
    states[:, 1] = lay.body[:, 1]
    states[:, 2] = 500.0 + lay.body[:, 2]
    return states, lay


def test_interior_member_of_five_layers_has_the_13_neighbours_of_table_3_1():
    f = Formation(swarmHeight=5, swarmWidth=5, NumInitUavs=200)
    states, lay = lattice_states(f, 200)
    ids, req, count = oracle_neighbours(states, np.ones(200, bool), np.zeros(200, np.int64), True,
                                        f.params())
    # a member of the centre layer, centre column, a few rows back
    centre = [i for i in range(200) if lay.body[i, 1] == 0 and lay.body[i, 2] == 0
              and lay.body[i, 0] <= -3 * B][0]
    assert count[centre] == 13
    got = sorted(np.round(req[centre, :13] / B, 4))
    assert got == sorted([1.0] * 3 + [0.7071] * 2 + [0.7071] * 6 + [1.0] * 2)
    for j, r in zip(ids[centre, :13], req[centre, :13]):
        d = np.linalg.norm(states[j, :3] - states[centre, :3])
        assert d == pytest.approx(r)
        assert states[j, 0] >= states[centre, 0]          # level or ahead, never behind


def test_single_layer_interior_member_has_five_and_the_leader_two():
    f = Formation(swarmHeight=1, NumInitUavs=60)
    states, lay = lattice_states(f, 60)
    _, _, count = oracle_neighbours(states, np.ones(60, bool), np.zeros(60, np.int64), True, f.params())
    assert count.max() == 5
    front_row = np.flatnonzero(lay.body[:, 0] == 0)
    assert set(count[front_row]) <= {1, 2}                # only left and right


def test_nearer_neighbour_shadows_one_behind_it():
    params = Formation().params()
    own = np.zeros(m.STATE_SIZE)
    cand_pos = np.array([[0.0, 2 * B, 0.0], [0.0, B, 0.0], [0.0, -B, 0.0]])
    ids = np.full(13, -1, np.int64)
    req = np.zeros(13)
    count = m.select_neighbours(own, np.array([5, 6, 7]), cand_pos, 3, params, ids, req)
    assert count == 2 and sorted(ids[:2]) == [6, 7]


def straight_route():
    return np.array([[0.0, 0.0, 0.0], [5000.0, 0.0, 0.0], [5000.0, 5000.0, 0.0]])


NO_REF = np.zeros((1, m.REF_SIZE))


def one_step(state, mode=m.MODE_WARP, nb_pos=None, nb_req=None, params=None, terrain=None,
             ref=NO_REF, tick=0):
    params = Formation(**THESIS).params() if params is None else params
    out = np.empty(m.STATE_SIZE)
    k = 0 if nb_pos is None else len(nb_pos)
    m.step(state, np.zeros((13, 3)) if nb_pos is None else nb_pos,
           np.ones(13) if nb_req is None else nb_req, np.zeros((13, 3)), k, mode,
           straight_route(), 3, ref, tick, params,
           np.zeros((1, 1)) if terrain is None else terrain, out)
    return out


def fresh_state(heading=0.0, speed=30.0):
    s = np.zeros(m.STATE_SIZE)
    s[m.Z] = 150.0
    s[m.HEADING] = s[m.REF_HEADING] = heading
    s[m.SPEED] = speed
    s[m.WAYPOINT] = 1
    return s


def test_turn_rate_and_speed_change_are_limited():
    f = Formation(**THESIS)
    params = f.params()
    s = fresh_state(heading=math.pi / 2)          # facing north, the lane runs east
    out = one_step(s)
    assert abs(m.wrap_angle(out[m.HEADING] - s[m.HEADING])) == pytest.approx(
        params[m.P_MAX_TURN_RATE] * f.simTimeInterval)
    # a neighbour far ahead pulls with full cohesion: speed may rise by 10 % only
    s = fresh_state()
    nb = np.array([[10 * B, 0.0, 150.0]])
    out = one_step(s, m.MODE_SYNC, nb, np.array([B]))
    assert out[m.SPEED] == pytest.approx(30.0 * (1 + f.maxSpeedChange))


def test_heading_change_over_pi_8_asks_for_a_sync():
    s = fresh_state()
    s[m.REF_HEADING] = -math.pi / 8 - 0.01
    assert int(one_step(s)[m.EVENTS]) & m.EVENT_HEADING
    assert not int(one_step(s, m.MODE_SYNC)[m.EVENTS]) & m.EVENT_HEADING


def test_terrain_following_holds_the_set_altitude_with_a_climb_limit():
    f = Formation(**THESIS)
    terrain = np.full((50, 50), 400.0)            # a 400 m plateau under the route
    from terrain_server.grid import Grid
    params = f.params((terrain, Grid(50, 50, 200.0, -1000.0, -5000.0)))
    s = fresh_state()
    out = one_step(s, params=params, terrain=terrain)
    assert out[m.VZ] == pytest.approx(f.maxClimbRate)          # climbs as fast as allowed
    s[m.Z] = 550.0
    for _ in range(40):
        s = one_step(s, params=params, terrain=terrain)
    assert s[m.Z] == pytest.approx(400.0 + f.swarmAltitude, abs=0.5)


@pytest.mark.parametrize("rules", ["thesis", "slot"])
def test_route_is_flown_to_its_end_and_the_uav_finishes(rules):
    f = Formation(NumInitUavs=1, percentPath=(100.0,), rules=rules,
                  flight_model="thesis" if rules == "thesis" else "fixed_wing")
    setup = build_swarm(f, [[(0, 0), (3000, 0), (3000, 1500), (0, 0)]])
    s = setup.states[0].copy()
    route, n = setup.route_of(0)
    events = 0
    for tick in range(2000):
        out = np.empty(m.STATE_SIZE)
        m.step(s, np.zeros((13, 3)), np.ones(13), np.zeros((13, 3)), 0, m.MODE_WARP, route, n,
               setup.ref_of(0), tick, setup.params, setup.terrain, out)
        s = out
        events |= int(s[m.EVENTS])
        if s[m.STATUS] == m.STATUS_FINISHED:
            break
    assert s[m.STATUS] == m.STATUS_FINISHED and events & m.EVENT_TURN
    assert math.hypot(s[m.X], s[m.Y]) < f.captureRadius + 100.0   # back at base


@pytest.mark.parametrize("rules", ["thesis", "slot"])
def test_percent_path_allocation_and_sausage_layout(rules):
    f = Formation(NumInitUavs=100, rules=rules, swarmHeight=3)
    assert f.subswarm_sizes() == [60, 10, 10, 10, 10]
    lay = layout(f, f.subswarm_sizes())
    for s in range(1, 5):
        ahead = lay.body[lay.subswarm == s - 1, 0].min()
        if rules == "thesis":
            assert lay.body[lay.subswarm == s, 0].max() <= ahead
        else:   # a row of its own, one empty row between
            assert lay.body[lay.subswarm == s, 0].max() == pytest.approx(ahead - B)


def test_bad_formation_input_names_the_parameter():
    with pytest.raises(SwarmInputError, match="swarmHeight"):
        formation_from_dict({"swarmHeight": 0})
    with pytest.raises(SwarmInputError, match="unknown formation parameter"):
        formation_from_dict({"swarmHieght": 3})
    with pytest.raises(SwarmInputError, match="at least two distinct waypoints"):
        build_swarm(Formation(percentPath=(100.0,)), [[(0, 0), (0, 0)]])


def test_metrics_of_a_perfect_and_a_disturbed_formation():
    f = Formation(NumInitUavs=60, swarmHeight=1)
    states, lay = lattice_states(f, 60)
    pos = np.stack([states[:, :3], states[:, :3]])
    pos[1, 30, 1] += 0.5 * B                      # one UAV half a separation sideways
    metrics = swarm_metrics([0, 1], pos, np.zeros((2, 60)), np.ones((2, 60), bool),
                            np.zeros(60), f.params(), 0.5)
    # a perfect lattice violates only where an edge member's empty slot holds a farther UAV
    assert metrics.violation_fraction[0] < 0.01
    assert metrics.violation_fraction[1] > metrics.violation_fraction[0] + 0.01
    assert 3.0 < metrics.neighbourhood_size[0] < 5.0


def test_closest_passes_count_only_the_live_uavs_of_the_serving_subswarm():
    from uav_agent.metrics import closest_passes
    position = np.zeros((3, 3, 2))
    position[:, 0] = [[0.0, 0.0], [100.0, 0.0], [200.0, 0.0]]      # sub-swarm 0
    position[:, 1] = [[0.0, 10.0], [300.0, 10.0], [300.0, 10.0]]   # sub-swarm 0, dead after tick 0
    position[:, 2] = [[300.0, 0.0], [300.0, 0.0], [300.0, 0.0]]    # sub-swarm 1, on the target
    alive = np.ones((3, 3), dtype=bool)
    alive[1:, 1] = False
    subswarm = np.array([0, 0, 1])
    assert closest_passes(position, alive, subswarm, [(0, 300.0, 0.0), (1, 300.0, 0.0), (2, 0.0, 0.0)]) == [
        100.0, 0.0, float("inf")]


# A joint's repair loop (750 m legs, 45 deg a vertex) beside a target, from a plan on the SRTM
# tile N38W115 (router_turns, clustered mission 9): the reference homes on the target and cuts
# the loop, the slots pass 1.4 km from its vertices.
REPAIR_LOOP_ROUTE = [[8475, 10875], [42375, 76125], [40125, 73875], [40125, 73125], [40875, 72375], [42375, 70875],
                     [43125, 70875], [43875, 71625], [43875, 72375], [43125, 73125], [40875, 73125], [41736, 70961],
                     [41625, 70125], [42375, 66375], [43125, 62625], [43875, 58875], [43875, 52875], [42375, 45375],
                     [28125, 31125], [28125, 30375], [8625, 10875], [8475, 10875]]


def test_a_slot_whose_reference_cut_a_loop_still_passes_its_waypoints_and_finishes():
    from uav_agent.batch import run_batch
    from uav_agent.formation import load_formation
    f = load_formation(os.path.join(os.path.dirname(__file__), "..", "..", "..", "config", "formation.yaml"),
                       {"NumInitUavs": 3, "swarmHeight": 1, "swarmWidth": 3})
    route = np.array(REPAIR_LOOP_ROUTE, dtype=float)
    over = np.zeros(len(route), dtype=bool)
    over[11] = True                                               # the target
    setup = build_swarm(f, [route], None, [3], [over])
    result = run_batch(setup, 14400.0, record=False)
    assert (result.states[:, m.STATUS] == m.STATUS_FINISHED).all(), result.states[:, m.WAYPOINT]
