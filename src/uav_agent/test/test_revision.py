"""Plan revisions in flight: the switch is continuous, the revised sub-swarm flies its new
route, and agents over the in-memory bus fly exactly the batch engine's trajectories across
two revisions and a loss, in both schedules."""
import math

import numpy as np
import pytest

from uav_agent import bus
from uav_agent import model as m
from uav_agent.batch import Checkpoint, checkpoint_steps, run_batch
from uav_agent.formation import Formation, SwarmInputError
from uav_agent.revision import Revision, RouteRevision, reference_pose, revise
from uav_agent.scenarios import thesis_routes
from uav_agent.swarm import build_swarm

DURATION_S = 150.0
DEPOT = (0.0, 0.0)
DETOUR = (-900.0, 2600.0)      # a new target for sub-swarm 1 at the first revision


@pytest.fixture(scope="module")
def setup():
    return build_swarm(Formation(NumInitUavs=40, swarmHeight=2),
                       thesis_routes(trunk_m=500.0, leg_m=700.0, legs=5))


def scripted(first_tick, second_tick):
    """A checkpoint that sends sub-swarm 1 to DETOUR and home at first_tick, then loses
    sub-swarm 2 and sends sub-swarm 0 straight home at second_tick."""
    def checkpoint(tick, states, flying, setup):
        if tick == first_tick:
            x, y, _ = reference_pose(setup, 1, tick)
            route = RouteRevision(1, np.array([(x, y), DETOUR, DEPOT]), np.array([False, True, False]))
            return Checkpoint([], Revision(1, tick, (route,), "test: new target"))
        if tick == second_tick:
            lost = np.flatnonzero((setup.layout.subswarm == 2) & flying).tolist()
            x, y, _ = reference_pose(setup, 0, tick)
            route = RouteRevision(0, np.array([(x, y), DEPOT]), np.array([False, False]))
            return Checkpoint(lost, Revision(2, tick, (route,), "test: loss", gone=(2,)))
        return Checkpoint()
    return checkpoint


def test_a_revision_starts_at_the_reference_pose_and_keeps_the_flown_rows(setup):
    tick = 2 * checkpoint_steps(setup.formation)
    x, y, heading = reference_pose(setup, 1, tick)
    revision = Revision(1, tick, (RouteRevision(1, np.array([(x, y), DETOUR, DEPOT]),
                                                np.array([False, True, False])),))
    after = revise(setup, revision)
    old, new = setup.refs[1], after.refs[1]
    assert np.array_equal(old[:tick, :m.R_WAYPOINT], new[:tick, :m.R_WAYPOINT])
    assert (new[tick, m.R_X], new[tick, m.R_Y], new[tick, m.R_HEADING]) == (x, y, heading)
    step = math.hypot(new[tick + 1, m.R_X] - x, new[tick + 1, m.R_Y] - y)
    assert step <= 1.05 * setup.formation.uavSpeed * setup.formation.simTimeInterval
    turn = abs(m.wrap_angle(new[tick + 1, m.R_HEADING] - heading))
    assert turn <= math.radians(setup.formation.maxBank)      # no jump in heading
    untouched = after.refs[3, :setup.ref_len[3], :m.R_BAND]
    assert np.array_equal(untouched, setup.refs[3, :setup.ref_len[3], :m.R_BAND])


def test_a_route_that_does_not_start_at_the_reference_is_refused(setup):
    revision = Revision(3, 60, (RouteRevision(1, np.array([(5.0, 5.0), DEPOT]), np.array([False, False])),))
    with pytest.raises(SwarmInputError, match="revision 3, sub-swarm 1: the route starts at"):
        revise(setup, revision)


@pytest.mark.parametrize("optimistic", [False, True])
def test_agents_fly_the_batch_trajectories_across_revisions(setup, optimistic):
    period = checkpoint_steps(setup.formation)
    checkpoint = scripted(2 * period, 4 * period)
    batch = run_batch(setup, DURATION_S, optimistic=optimistic, checkpoint=checkpoint)
    assert [r.number for r in batch.revisions] == [1, 2]
    seen, schedule, _, revisions, switches = bus.fly_agents(setup, DURATION_S, optimistic, checkpoint=checkpoint)
    assert [r.tick for r in revisions] == [r.tick for r in batch.revisions]
    assert bus.switch_divergences(switches) == 0 and all(len(s[2]) > 0 for s in switches)
    assert bus.deviation(seen, batch.track, setup.num_uavs) <= 1e-9
    assert schedule.steps_per_mode == batch.schedule.steps_per_mode
    lost = np.flatnonzero(setup.layout.subswarm == 2)
    assert not any((int(u), t) in seen for u in lost for t in range(4 * period + 1, 4 * period + 40))
    ticks, position, *_ = batch.track.arrays()
    members = setup.layout.subswarm == 1
    closest = np.hypot(*(position[:, members, :2].mean(axis=1) - DETOUR).T).min()
    assert closest < 150.0, f"sub-swarm 1's centre came no nearer than {closest:.0f} m to its new target"


def test_both_schedules_fly_the_same_revised_trajectories(setup):
    period = checkpoint_steps(setup.formation)
    lock = run_batch(setup, DURATION_S, checkpoint=scripted(2 * period, 4 * period))
    warp = run_batch(setup, DURATION_S, optimistic=True, checkpoint=scripted(2 * period, 4 * period))
    by_tick = dict(zip(warp.track.ticks, warp.track.position))
    worst = max(float(np.abs(by_tick[t] - p).max()) for t, p in zip(lock.track.ticks, lock.track.position)
                if t in by_tick)
    assert worst == 0.0
