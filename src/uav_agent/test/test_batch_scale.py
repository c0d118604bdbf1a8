"""The batch engine at scale: the parallel kernels equal the serial run bit for bit, and the
grid searches (initial neighbourhoods, deconfliction's slot pairs) find exactly what a
search over every pair finds."""
import numba
import numpy as np
import pytest

from uav_agent import model as m
from uav_agent.batch import run_batch
from uav_agent.formation import Formation
from uav_agent.reference import _conflict_ticks
from uav_agent.scenarios import thesis_routes
from uav_agent.swarm import build_swarm, oracle_neighbours


def swarm(n=600):
    return build_swarm(Formation(NumInitUavs=n, swarmWidth=10, swarmHeight=3),
                       thesis_routes(trunk_m=500.0, leg_m=1500.0, legs=4))


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="one core: nothing runs in parallel")
def test_the_parallel_batch_engine_equals_the_serial_one_bit_for_bit():
    setup = swarm()
    runs = []
    for threads in (1, numba.config.NUMBA_NUM_THREADS):
        numba.set_num_threads(threads)
        try:
            runs.append(run_batch(setup, 240.0, optimistic=True))
        finally:
            numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    serial, parallel = runs
    assert serial.schedule.steps_per_mode[2] > 0 and serial.schedule.rollbacks > 0   # every mode ran
    assert np.array_equal(serial.states, parallel.states)
    assert np.array_equal(np.array(serial.track.position), np.array(parallel.track.position))
    assert serial.schedule.steps_per_mode == parallel.schedule.steps_per_mode
    assert serial.arrival_ticks == parallel.arrival_ticks


def every_pair_neighbours(states, alive, subswarm, same, params):
    n = len(states)
    ids = np.full((n, m.MAX_NEIGHBOURS), -1, dtype=np.int64)
    req = np.zeros((n, m.MAX_NEIGHBOURS))
    count = np.zeros(n, dtype=np.int64)
    reach = params[m.P_RANGE]
    for i in np.flatnonzero(alive):
        d = states[:, :3] - states[i, :3]
        near = (d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2] <= reach * reach) & alive
        near[i] = False
        if same:
            near &= subswarm == subswarm[i]
        cand = np.flatnonzero(near)
        count[i] = m.select_neighbours(states[i], cand, np.ascontiguousarray(states[cand, :3]),
                                       len(cand), params, ids[i], req[i])
    return ids, req, count


@pytest.mark.parametrize("same", [False, True])
def test_grid_neighbourhoods_equal_those_over_every_pair(same):
    rng = np.random.default_rng(3)
    setup = swarm(400)
    states = setup.states.copy()
    states[:, :3] += rng.normal(0.0, 0.3 * setup.params[m.P_RANGE], (len(states), 3))
    alive = rng.random(len(states)) > 0.1
    subswarm = setup.subswarm.astype(np.int64)
    got = oracle_neighbours(states, alive, subswarm, same, setup.params)
    want = every_pair_neighbours(states, alive, subswarm, same, setup.params)
    assert (got[2] > 3).mean() > 0.5            # crowded enough to choose among candidates
    for a, b in zip(got, want):
        assert np.array_equal(a, b)


def test_grid_conflict_ticks_equal_those_over_every_slot_pair():
    rng = np.random.default_rng(5)
    ticks = 400
    limit = 13.0

    def reference(offset):
        ref = np.zeros((ticks, m.REF_SIZE))
        t = np.arange(ticks)
        ref[:, m.R_X] = 30.0 * t * np.cos(0.002 * t) + offset[0]
        ref[:, m.R_Y] = 30.0 * t * np.sin(0.004 * t) + offset[1]
        ref[:, m.R_HEADING] = 0.01 * t + offset[2]
        return ref

    a = reference((0.0, 0.0, 0.0)), rng.uniform(-300, 300, 900), rng.uniform(-60, 60, 900)
    b = reference((150.0, 20.0, 0.5)), rng.uniform(-100, 100, 70), rng.uniform(-60, 60, 70)
    radius = [float(np.hypot(f, lane).max()) for _, f, lane in (a, b)]
    got = _conflict_ticks(*a, ticks, *b, ticks - 50, *radius, limit)
    want = np.zeros(ticks - 50, dtype=bool)
    for t in range(ticks - 50):
        xy = []
        for ref, fore, lane in (a, b):
            ch, sh = np.cos(ref[t, m.R_HEADING]), np.sin(ref[t, m.R_HEADING])
            xy.append(np.stack([ref[t, m.R_X] + ch * fore - sh * lane,
                                ref[t, m.R_Y] + sh * fore + ch * lane], axis=1))
        d2 = ((xy[0][:, None, :] - xy[1][None, :, :]) ** 2).sum(axis=2)
        want[t] = (d2 < limit * limit).any()
    assert 0 < want.sum() < len(want)
    assert np.array_equal(got, want)
    assert np.array_equal(_conflict_ticks(*b, ticks - 50, *a, ticks, *radius[::-1], limit), want)
