"""Agents exchanging states over an in-memory bus (every state delivered, in publish order)
fly exactly the batch engine's trajectories, in both schedules."""
import numpy as np
import pytest

from uav_agent import bus
from uav_agent.agent import AgentCore, NeighbourState
from uav_agent.batch import run_batch
from uav_agent.formation import Formation
from uav_agent.scenarios import thesis_routes
from uav_agent.swarm import build_swarm

DURATION_S = 90.0


@pytest.fixture(scope="module", params=["slot", "slot_mixed", "thesis"])
def setup(request):
    """Slot rules (the default), slot rules with neighbours from every sub-swarm, and the
    thesis' rules on its kinematics."""
    kw = {"slot": {}, "slot_mixed": dict(sameSubswarmNeighbours=False),
          "thesis": dict(rules="thesis", flight_model="thesis")}[request.param]
    return build_swarm(Formation(NumInitUavs=40, swarmHeight=3, **kw),
                       thesis_routes(trunk_m=500.0, leg_m=700.0, legs=5))


def fly_agents(setup, optimistic):
    seen, schedule, most_wanted, _, _ = bus.fly_agents(setup, DURATION_S, optimistic)
    return seen, schedule, most_wanted


@pytest.mark.parametrize("optimistic", [False, True])
def test_agents_fly_the_batch_trajectories(setup, optimistic):
    batch = run_batch(setup, DURATION_S)
    seen, schedule, most_wanted = fly_agents(setup, optimistic)
    worst = max(float(np.abs(seen[(u, t)] - position[u]).max())
                for t, position in zip(batch.track.ticks, batch.track.position)
                for u in range(setup.num_uavs))
    assert worst <= 1e-9
    assert schedule.steps_per_mode == batch.schedule.steps_per_mode
    assert 0 < most_wanted <= 13
    assert (schedule.rollbacks > 0) == optimistic


def test_batch_optimistic_windows_change_nothing(setup):
    lock = run_batch(setup, DURATION_S)
    warp = run_batch(setup, DURATION_S, optimistic=True)
    assert warp.schedule.rollbacks > 0
    assert np.array_equal(lock.states, warp.states)


def test_states_beyond_any_window_or_grant_are_counted_and_never_kept(setup):
    from sim_clock.protocol import MAX_EPOCHS_AHEAD, MAX_WINDOW_STEPS
    agent = AgentCore(0, setup)
    view = NeighbourState((0.0, 0.0, 0.0), np.zeros(0, dtype=np.int64), np.zeros((0, 3)))
    assert agent.receive(1, 2 * MAX_WINDOW_STEPS + 1, 0, view) == "tick beyond any window"
    assert agent.receive(1, 5, MAX_EPOCHS_AHEAD + 1, view) == "epoch beyond any grant"
    assert agent.receive(1, 2 * MAX_WINDOW_STEPS, MAX_EPOCHS_AHEAD, view) is None   # the limits themselves are legal
    assert agent.rejected == {"tick beyond any window": 1, "epoch beyond any grant": 1}
    assert (1, 2 * MAX_WINDOW_STEPS + 1) not in agent.inbox and (1, 5) not in agent.inbox
    agent.floor = 100
    assert agent.receive(1, 99, 0, view) is None and agent.stale == 1 and (1, 99) not in agent.inbox


def test_the_first_state_of_a_tick_and_epoch_stays(setup):
    agent = AgentCore(0, setup)
    first, second = (NeighbourState((float(x), 0.0, 0.0), np.zeros(0, dtype=np.int64), np.zeros((0, 3)))
                     for x in (1, 2))
    agent.receive(1, 3, 0, first)
    agent.receive(1, 3, 0, second)                 # a second, different state of one epoch: forged
    assert agent.inbox[(1, 3)] == (0, first)
    agent.receive(1, 3, 1, second)                 # a newer epoch replaces it (after a rollback)
    assert agent.inbox[(1, 3)] == (1, second)
