"""Time on target: sub-swarms whose paths to their targets differ by 30 % and more arrive
together, or at a set time, flown by the batch engine (the agents' step)."""
import math

import numpy as np
import pytest

from uav_agent.batch import run_batch
from uav_agent.formation import Formation, SwarmInputError
from uav_agent.swarm import build_swarm
from uav_agent.timing import Timing

DEPOT = np.array([0.0, 0.0])
TARGETS = [np.array([6000.0, 5000.0]), np.array([-3000.0, 9500.0]), np.array([2000.0, -13500.0])]
RADIUS = 150.0


def routes():
    # out and back to each target, bent a little so that it is not one straight line
    out = []
    for t in TARGETS:
        side = np.array([-t[1], t[0]]) / np.hypot(*t) * 1500.0
        out.append([DEPOT, 0.5 * t + side, t, 0.5 * t - side, DEPOT])
    return out


def first_arrivals(setup, result, step_s):
    ticks, position, _, alive, _ = result.track.arrays()
    arrivals = []
    for s, t in enumerate(TARGETS):
        members = setup.subswarm == s
        d = np.hypot(position[:, members, 0] - t[0], position[:, members, 1] - t[1])
        inside = np.flatnonzero(((d <= RADIUS) & alive[:, members]).any(axis=1))
        arrivals.append(ticks[inside[0]] * step_s if len(inside) else math.inf)
    return arrivals


@pytest.mark.parametrize("at", [math.nan, 700.0])
def test_timed_subswarms_arrive_together_or_on_time(at):
    f = Formation(NumInitUavs=18, percentPath=(34.0, 33.0, 33.0))
    lengths = [np.hypot(*t) for t in TARGETS]
    assert max(lengths) / min(lengths) > 1.3
    timing = Timing([[False, False, True, False, False]] * 3, at, RADIUS)
    setup = build_swarm(f, routes(), timing=timing)
    plan = setup.timing
    assert plan.stretch_m, "the shortest route should need a stretch beyond the slowest airspeed"
    result = run_batch(setup, 1500.0)
    arrivals = first_arrivals(setup, result, f.simTimeInterval)
    assert max(arrivals) - min(arrivals) <= 2.0, arrivals
    if not math.isnan(at):
        assert max(abs(a - at) for a in arrivals) <= 2.0, arrivals
    assert all(abs(a - plan.planned_s[s]) <= 2.0 for s, a in enumerate(arrivals)), (arrivals, plan.planned_s)


def test_a_time_too_early_for_the_farthest_is_refused_with_the_reason():
    f = Formation(NumInitUavs=18, percentPath=(34.0, 33.0, 33.0))
    with pytest.raises(SwarmInputError, match="sub-swarm 2 cannot arrive before"):
        build_swarm(f, routes(), timing=Timing([[False, False, True, False, False]] * 3, 100.0, RADIUS))
