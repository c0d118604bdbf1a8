"""CBBA among the leads (router.cbba, router.consensus) over a channel model: conflict-free,
settled within its bound, the value near the exact assignment's, losses and silence."""
import math

import numpy as np
import pytest

from router.cbba import Bidder, Tasks, route_score
from router.consensus import leads_of, run_auction, settle_bound
from router.retask import Vehicle, assign
from uav_agent.channel import Channel, Comms

DEPOT = (0.0, 0.0)


def mission(seed, agents=4, targets=10, capacity=3, reach=math.inf):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-20000.0, 20000.0, size=(targets, 2))
    tasks = Tasks(np.arange(targets), xy, rng.integers(1, 4, size=targets).astype(float), np.ones(targets, np.int64))
    starts = rng.uniform(-8000.0, 8000.0, size=(agents, 2))
    bidders = [Bidder(a, tuple(starts[a]), DEPOT, capacity, reach) for a in range(agents)]
    return tasks, bidders


def positions(bidders, spacing=None):
    """Every lead where its start is (or on a line `spacing` m apart: a chain of links)."""
    if spacing is None:
        return {b.agent: (*b.start, 1000.0) for b in bidders}
    return {b.agent: (b.agent * spacing, 0.0, 1000.0) for b in bidders}


def exact_value(tasks, bidders):
    """The central re-planner's assignment (retask.assign, exact) on the same estimate."""
    nodes = np.vstack([DEPOT, [b.start for b in bidders], tasks.xy])
    length = np.hypot(*(nodes[:, None, :] - nodes[None, :, :]).transpose(2, 0, 1))
    chosen = assign(length, [Vehicle(b.agent, b.capacity, b.reach_m) for b in bidders], tasks.demand, tasks.value)
    return sum(tasks.value[t] for r in chosen.routes.values() for t in r)


@pytest.mark.parametrize("seed", range(6))
def test_the_leads_agree_on_a_conflict_free_allocation_near_the_exact_value(seed):
    tasks, bidders = mission(seed)
    leads = leads_of(bidders, tasks)
    out = run_auction(leads, Channel(Comms(range_m=1e6)), positions(bidders))
    assert out.settled and not out.conflicts
    served = [t for r in out.routes.values() for t in r]
    assert len(served) == len(set(served)) <= 3 * len(bidders)
    value = sum(tasks.value[t] for t in served)
    assert value >= 0.9 * exact_value(tasks, bidders)
    # every lead ends knowing the same winners
    z = {tuple(lead.z) for lead in leads.values()}
    assert len(z) == 1


def test_a_chain_of_links_settles_within_the_bound_and_relays_carry_it():
    tasks, bidders = mission(11, agents=5, targets=12)
    leads = leads_of(bidders, tasks)
    chain = positions(bidders, spacing=20000.0)      # each lead hears only its two neighbours
    out = run_auction(leads, Channel(Comms(range_m=25000.0, relay=False)), chain)
    assert out.settled and not out.conflicts
    assert out.rounds <= len(tasks.ids) * (len(bidders) - 1) + settle_bound(len(bidders)) + 10


@pytest.mark.parametrize("loss", [0.1, 0.3])
def test_lossy_links_still_end_conflict_free(loss):
    for seed in range(4):
        tasks, bidders = mission(20 + seed)
        out = run_auction(leads_of(bidders, tasks), Channel(Comms(range_m=1e6, loss=loss, seed=seed)),
                          positions(bidders))
        assert out.settled and not out.conflicts, (seed, out.conflicts)


def test_event_driven_messages_are_far_fewer_than_full_broadcast():
    tasks, bidders = mission(3, agents=6, targets=14)
    channel = Channel(Comms(range_m=1e6))
    event = run_auction(leads_of(bidders, tasks), channel, positions(bidders))
    full = run_auction(leads_of(bidders, tasks), Channel(Comms(range_m=1e6)), positions(bidders), full_broadcast=True)
    assert event.routes == full.routes                 # the same allocation
    assert event.messages <= 0.5 * full.messages


def test_a_silent_leads_targets_go_to_the_others():
    tasks, bidders = mission(5, agents=3, targets=6, capacity=6)
    leads = leads_of(bidders, tasks, silence_rounds=6)
    first = run_auction(leads, Channel(Comms(range_m=1e6)), positions(bidders))
    gone = max(first.routes, key=lambda a: len(first.routes[a]))
    assert first.routes[gone]
    del leads[gone]                                    # its sub-swarm is lost: it says nothing more
    rest = {b.agent: b for b in bidders if b.agent != gone}
    after = run_auction(leads, Channel(Comms(range_m=1e6)), positions(rest.values()))
    served = sorted(t for r in after.routes.values() for t in r)
    assert served == sorted(tasks.ids.tolist()) and not after.conflicts


def test_frozen_targets_stay_with_their_lead_and_bids_respect_capacity_and_reach():
    tasks, bidders = mission(7, agents=2, targets=6, capacity=2)
    leads = leads_of(bidders, tasks, frozen={0: (0,)})
    out = run_auction(leads, Channel(Comms(range_m=1e6)), positions(bidders))
    assert out.routes[0][0] == int(tasks.ids[0]) and int(tasks.ids[0]) not in out.routes[1]
    assert all(len(r) <= 2 for r in out.routes.values())
    short = [Bidder(b.agent, b.start, DEPOT, 3, 1.0) for b in bidders]      # one metre of reach: nothing fits
    nothing = run_auction(leads_of(short, tasks), Channel(Comms(range_m=1e6)), positions(short))
    assert all(not r for r in nothing.routes.values())
    assert route_score(bidders[0], tasks, []) < 0            # the way home costs a little, nothing brings value
