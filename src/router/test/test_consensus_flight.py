"""The consensus decider (router.consensus_flight) without ROS: a sub-swarm gone is told by
its silence where its beacon was expected, never by the world; a lead out of reach is not
taken for gone until it is forgotten; each event is known first to the sub-swarm that
perceived it and to the others only when told; the information check catches a decision
that used what its lead never received."""
import math
from types import SimpleNamespace

import numpy as np
import pytest
from two_subswarms import DEPOT, GRID, TARGETS, flat_paths, two_subswarms

from router.consensus_flight import Consensus, repeat_rounds
from router.monitor import Happened, Monitor, World
from uav_agent.batch import checkpoint_steps
from uav_agent.channel import Comms

HIDDEN = np.array([False, False, True])
OPEN_SKY = Comms(line_of_sight=False)


@pytest.fixture(scope="module")
def setup():
    return two_subswarms()


@pytest.fixture(scope="module")
def paths():
    return flat_paths()


def decider(setup, paths, comms=OPEN_SKY, **options):
    mission = SimpleNamespace(targets=TARGETS, demand=np.array([0, 1, 1, 1]), value=np.array([1.0, 1.0, 2.0]),
                              capacity=3, endurance_s=math.inf, depot=DEPOT, hidden=HIDDEN)
    world = World(TARGETS, HIDDEN, 150.0, 500.0, [], np.zeros(0, dtype=bool),
                  np.zeros((0, GRID.rows, GRID.cols), np.float32), GRID, 60.0)
    monitor = Monitor(world, checkpoint_steps(setup.formation), setup.formation.simTimeInterval)
    return Consensus(mission, monitor, {0: [0], 1: [1]}, lambda known: paths.paths, GRID.cell_size, comms,
                     np.zeros((GRID.rows, GRID.cols)), GRID, **options)


def test_a_lead_whose_expected_beacons_stop_is_taken_for_gone_and_its_target_taken_over(setup, paths):
    c = decider(setup, paths)
    period = checkpoint_steps(setup.formation)
    both = np.ones(setup.num_uavs, dtype=bool)
    only_0 = setup.layout.subswarm == 0
    assert c.decide(period, both, setup).revision is None and c.presumed[0] == set()
    assert c.knowledge[0].routes[1] == [1]                    # its route, as its beacon told it
    c.decide(2 * period, only_0, setup, declared=list(np.flatnonzero(~only_0)))
    assert c.presumed[0] == set() and c.missed[0][1] == 1      # one beacon missed: maybe lost
    assert all(h.kind != "lost" for h in c.monitor.log)        # the world told nobody
    c.decide(3 * period, only_0, setup)
    assert c.presumed[0] == {1} and c.pending is not None      # two missed: gone, and an auction
    assert c.auctions[-1]["causes"] == ["subswarm_gone"] and c.auctions[-1]["settled"]
    apply = c.pending[0]
    assert apply > 3 * period and apply % period == 0          # in force from a later checkpoint
    revision = c.decide(apply, only_0, setup).revision
    assert revision is not None and revision.tick == apply and [r.subswarm for r in revision.routes] == [0]
    assert set(c.serving[0]) >= {0, 1}
    assert c.information_violations() == []


def test_a_lead_out_of_reach_is_not_gone_until_forgotten(setup, paths):
    c = decider(setup, paths, Comms(range_m=1.0, line_of_sight=False), forget_checkpoints=3)
    period = checkpoint_steps(setup.formation)
    both = np.ones(setup.num_uavs, dtype=bool)
    for k in range(1, 4):
        c.decide(k * period, both, setup)
        assert c.presumed[0] == set() and c.missed[0][1] == 0  # never expected: its route unknown
    c.decide(4 * period, both, setup)
    assert c.presumed[0] == {1} and c.presumed[1] == {0}       # not heard of for too long


def test_an_event_is_known_to_its_perceiver_and_to_the_others_only_when_told(setup, paths):
    found = Happened(10, "target_found", 0, target=2)
    heard = decider(setup, paths)
    heard._perceive([found], {0, 1}, 10)
    assert heard.knowledge[0].known[2] == ("perceived", 10) and 2 not in heard.knowledge[1].known
    assert 2 not in heard.eligible(1) and 2 in heard.eligible(0)
    period = checkpoint_steps(setup.formation)
    heard._beacons({0, 1}, heard.positions(setup, {0, 1}, period), period, setup)
    assert heard.knowledge[1].known[2] == ("told", 0, (1, period), 1)     # the beacon's exchange, a hop
    cut_off = decider(setup, paths, Comms(range_m=1.0, line_of_sight=False, ground_station=False))
    cut_off._perceive([found], {0, 1}, 10)
    cut_off._beacons({0, 1}, cut_off.positions(setup, {0, 1}, period), period, setup)
    assert 2 not in cut_off.knowledge[1].known


def test_the_information_check_catches_a_decision_on_what_its_lead_never_received(setup, paths):
    c = decider(setup, paths)
    auction = (2, 60)                                          # the channel's key of the auction at tick 60
    c.decisions.append(dict(tick=60, subswarm=1, route=[1, 2], known={1: "takeoff", 2: ("told", 0, auction, 3)},
                            threats={}, told=[(auction, 3, 0)]))
    c.decisions.append(dict(tick=60, subswarm=0, route=[2], known={2: ("perceived", 60)},
                            threats={7: ("perceived", 60)}, told=[]))
    # a message the channel never delivered; a find and a threat the world never showed it
    assert [(v["subswarm"], v.get("target", v.get("threat"))) for v in c.information_violations()] == \
        [(1, 2), (0, 2), (0, 7)]
    c.channel.deliveries.add((auction, 0, 1, 3))               # the channel did deliver it
    c.monitor.log += [Happened(60, "target_found", 0, target=2), Happened(60, "threat_revealed", 0, threat=7)]
    assert c.information_violations() == []


def test_a_change_is_repeated_until_its_loss_is_unlikely():
    assert [repeat_rounds(p) for p in (0.0, 0.1, 0.3, 0.5)] == [0, 1, 3, 6]
    assert all(p ** (repeat_rounds(p) + 1) <= 0.01 + 1e-12 for p in (0.1, 0.3, 0.5))
