"""Agents over an in-memory bus (no ROS): every AgentCore of a swarm stepped by the same
schedule as the clock, every state delivered to every agent in publish order, and the same
checkpoints and revisions the batch engine takes. It checks the agents' protocol logic
against the batch engine without DDS (tests, and a reference for the graph runs)."""
import numpy as np

from sim_clock.protocol import steps

from .agent import AgentCore, NeighbourState
from .batch import checkpoint_steps, make_schedule
from .revision import revise


def fly_agents(setup, duration_s, optimistic, checkpoint=None):
    """(positions by (uav, tick), the Schedule, the most neighbours an agent wanted, revisions,
    switches). checkpoint: as run_batch's, asked at the same ticks with the agents' own states;
    switches: for each revision, (number, tick, the agents flying at its tick, the
    (revision, tick) each of them switched at)."""
    agents = [AgentCore(i, setup) for i in range(setup.num_uavs)]
    schedule = make_schedule(setup, steps(duration_s, setup.formation.simTimeInterval), optimistic)
    period = checkpoint_steps(setup.formation)
    seen = {}
    most_wanted = 0
    revisions = []
    switches = []
    checked = -1

    def deliver(agent, published):
        view = NeighbourState(tuple(published.state[:3]), published.nb_ids.astype(np.int64),
                              published.carried_pos)
        for other in agents:
            other.receive(agent.uav, published.tick, agent.epoch, view)
        seen[(agent.uav, published.tick)] = published.state[:3].copy()

    for agent in agents:
        deliver(agent, agent.current())
    while not schedule.done:
        if checkpoint is not None and schedule.tick % period == 0 and schedule.tick > max(checked, 0):
            checked = schedule.tick
            states = np.array([a.state for a in agents])
            flying = np.array([not a.done and not a.finished for a in agents])
            decided = checkpoint(checked, states, flying, setup)
            for uav in decided.lost:
                schedule.remove(int(uav))
            if decided.revision is not None:
                setup = revise(setup, decided.revision)
                revisions.append(decided.revision)
                pending = decided.revision
            else:
                pending = None
        else:
            pending = None
        grant = schedule.grant()
        todo = [a for a in agents if not a.done]
        for agent in todo:
            agent.start(grant)
            if pending is not None and not agent.done:
                agent.switch(setup, pending)
        if pending is not None:
            flying = [a for a in todo if not a.done]
            switches.append((pending.number, pending.tick, [a.uav for a in flying],
                             [a.switched[-1] if a.switched else None for a in flying]))
        todo = [a for a in todo if a.grant is not None]
        acks = {}
        while todo:
            waiting = []
            for agent in todo:
                most_wanted = max(most_wanted, len(agent.wanted()))
                result = agent.advance()
                if result is None:
                    waiting.append(agent)
                    continue
                for published in result[0]:
                    deliver(agent, published)
                acks[agent.uav] = result[1]
            if len(waiting) == len(todo):
                raise RuntimeError(f"tick {grant.tick}: agents {[a.uav for a in waiting]} wait for each other")
            todo = waiting
        schedule.complete(acks)
    return seen, schedule, most_wanted, revisions, switches


def switch_divergences(switches) -> int:
    """Agents flying at a revision's tick that did not switch to it at that tick."""
    return sum(record != (number, tick) for number, tick, _, records in switches for record in records)


def deviation(seen, track, num_uavs):
    """Largest distance (m, any axis) between the agents' positions and the batch track's at
    every recorded tick of every UAV that flew it."""
    worst = 0.0
    for t, position in zip(track.ticks, track.position):
        for u in range(num_uavs):
            if (u, t) in seen:
                worst = max(worst, float(np.abs(seen[(u, t)] - position[u]).max()))
    return worst

