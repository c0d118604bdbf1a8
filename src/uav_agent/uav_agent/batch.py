"""The batch engine: every UAV in arrays, the same step function and the same discovery rule
as the agent nodes, the same schedule as the sim clock; deterministic. Discovery "local" is
the agents' rule (neighbours and their neighbours); "oracle" gives every UAV global knowledge
(Kadrovach's model) and exists for comparison only."""
from dataclasses import dataclass, field
import time

import numba as nb
import numpy as np

from sim_clock.protocol import TURN_SYNC, WARP, ack_flags, steps, warp_stops
from sim_clock.schedule import Ack, Schedule

from . import model as m
from .swarm import SwarmSetup, gather_positions, oracle_neighbours


@dataclass
class Track:
    """What a run recorded, one row per tick (the same fields a bag's UavState carries)."""
    step_s: float
    ticks: list = field(default_factory=list)
    position: list = field(default_factory=list)    # (n, 3) per tick
    heading: list = field(default_factory=list)     # (n,)
    alive: list = field(default_factory=list)       # (n,) bool: flying at that tick
    nb_count: list = field(default_factory=list)    # (n,) size of each agent's own neighbourhood
    modes: list = field(default_factory=list)       # mode of the step that starts at that tick

    def add(self, tick, states, alive, nb_count, mode):
        self.ticks.append(tick)
        self.position.append(states[:, :3].copy())
        self.heading.append(states[:, m.HEADING].copy())
        self.alive.append(alive.copy())
        self.nb_count.append(nb_count.copy())
        self.modes.append(mode)

    def arrays(self):
        return (np.array(self.ticks), np.array(self.position), np.array(self.heading),
                np.array(self.alive), np.array(self.nb_count))


@dataclass
class BatchResult:
    states: np.ndarray
    track: Track
    schedule: Schedule
    wall_s: float
    steps: int
    arrival_ticks: dict         # uav -> ticks at which it passed turn waypoints / finished


@nb.njit(cache=True)
def neighbour_positions(states, ids, count, out):
    """out[:count] = the positions in `states` of the UAVs ids[:count]."""
    for j in range(count):
        u = ids[j]
        out[j, 0] = states[u, m.X]
        out[j, 1] = states[u, m.Y]
        out[j, 2] = states[u, m.Z]


@nb.njit(cache=True)
def discover_all(states, mode, nb_ids, nb_req, nb_count, carried_pos, removed, subswarm,
                 same_subswarm, params, active, out_ids, out_req, out_count):
    """model.neighbourhood for every active UAV, each fed its neighbours' states at this tick."""
    n = states.shape[0]
    k13 = m.MAX_NEIGHBOURS
    nb_pos = np.empty((k13, 3))
    c_ids = np.empty((k13, k13), dtype=np.int64)
    c_count = np.empty(k13, dtype=np.int64)
    c_pos = np.empty((k13, k13, 3))
    for i in range(n):
        if not active[i]:
            out_count[i] = 0
            continue
        neighbour_positions(states, nb_ids[i], nb_count[i], nb_pos)
        for j in range(nb_count[i]):
            u = nb_ids[i, j]
            m.carry(j, nb_ids[u], carried_pos[u], nb_count[u], c_ids, c_count, c_pos)
        out_count[i] = m.neighbourhood(i, states[i], mode, nb_ids[i], nb_req[i], nb_count[i],
                                       nb_pos, c_ids, c_count, c_pos, removed, subswarm,
                                       same_subswarm, params, out_ids[i], out_req[i])


@nb.njit(cache=True)
def step_all(states, out, tick, mode, nb_ids, nb_req, nb_count, active, routes, route_len, refs,
             ref_len, subswarm, params, terrain):
    """model.step for every active UAV with its neighbours' positions in `states` (and their
    slots, which the plan gave them: every state keeps its own)."""
    n = states.shape[0]
    nb_pos = np.empty((m.MAX_NEIGHBOURS, 3))
    nb_slot = np.empty((m.MAX_NEIGHBOURS, 3))
    for i in range(n):
        if not active[i]:
            for q in range(m.STATE_SIZE):
                out[i, q] = states[i, q]
            out[i, m.EVENTS] = 0.0
            continue
        neighbour_positions(states, nb_ids[i], nb_count[i], nb_pos)
        s = subswarm[i]
        m.neighbour_slots(states, nb_ids[i], nb_count[i], subswarm, s, nb_slot)
        m.step(states[i], nb_pos, nb_req[i], nb_slot, nb_count[i], mode, routes[s], route_len[s],
               refs[s, : ref_len[s]], tick, params, terrain, out[i])


def make_schedule(setup: SwarmSetup, end_tick: int, optimistic: bool) -> Schedule:
    f = setup.formation
    dt = f.simTimeInterval
    schedule = Schedule(steps(f.syncPeriod, dt), steps(f.syncDuration, dt), end_tick, optimistic)
    for uav in range(setup.num_uavs):
        schedule.add_agent(uav, int(setup.subswarm[uav]))
    return schedule


def run_batch(setup: SwarmSetup, duration_s: float, optimistic=False, discovery="local",
              record=True, progress=None) -> BatchResult:
    """Simulate duration_s seconds. optimistic=True runs the warp windows of the optimistic
    schedule with rollback (whole-swarm snapshots), which must not change any trajectory."""
    if discovery not in ("local", "oracle"):
        raise ValueError(f"discovery must be 'local' or 'oracle', not {discovery!r}")
    f = setup.formation
    end_tick = steps(duration_s, f.simTimeInterval)
    n = setup.num_uavs
    states = setup.states.copy()
    nb_ids, nb_req = setup.nb_ids.copy(), setup.nb_req.copy()
    nb_count, carried = setup.nb_count.copy(), setup.carried_pos.copy()
    removed = np.zeros(n, dtype=np.bool_)
    subswarm = setup.subswarm.astype(np.int64)
    same = f.sameSubswarmNeighbours
    schedule = make_schedule(setup, end_tick, optimistic)
    track = Track(f.simTimeInterval)
    arrivals = {}
    args = (setup.routes, setup.route_len, setup.refs, setup.ref_len, subswarm, setup.params,
            setup.terrain)
    new_ids, new_req = np.empty_like(nb_ids), np.empty_like(nb_req)
    new_count = np.empty_like(nb_count)
    nxt = np.empty_like(states)
    started = time.perf_counter()
    stepped = 0
    last_report = started
    while not schedule.done:
        g = schedule.grant()
        for uav in g.removed:
            removed[uav] = True
        active = ~removed
        if record:
            track.add(g.tick, states, active & (states[:, m.STATUS] != m.STATUS_FINISHED),
                      nb_count, g.mode)
        if g.mode != WARP:
            if discovery == "oracle" and g.mode != TURN_SYNC:
                new_ids, new_req, new_count = oracle_neighbours(states, active, subswarm, same,
                                                                setup.params)
            else:
                discover_all(states, g.mode, nb_ids, nb_req, nb_count, carried, removed, subswarm,
                             same, setup.params, active, new_ids, new_req, new_count)
            nb_ids, new_ids = new_ids, nb_ids
            nb_req, new_req = new_req, nb_req
            nb_count, new_count = new_count, nb_count
            carried = gather_positions(states, nb_ids, nb_count)
        if g.window == 1:
            step_all(states, nxt, g.tick, g.mode, nb_ids, nb_req, nb_count, active, *args)
            states, nxt = nxt, states
            acks = {int(u): Ack(g.tick + 1, ack_flags(states[u, m.EVENTS]), int(states[u, m.TURNS]))
                    for u in np.flatnonzero(active)}
            stepped += 1
        else:
            states, acks, snapshots = _warp_window(g, states, active, nb_ids, nb_req, nb_count, args)
            stepped += g.window
        outcome = schedule.complete(acks)
        if outcome.rollback:
            states = snapshots[outcome.next_tick]
        for uav, ack in acks.items():
            if ack.flags and ack.reached <= outcome.next_tick:
                arrivals.setdefault(uav, []).append((ack.reached, ack.flags))
        if progress and time.perf_counter() - last_report > 5.0:
            last_report = time.perf_counter()
            progress(f"batch: sim time {outcome.next_tick * f.simTimeInterval:.1f} s of "
                     f"{duration_s:.0f} s, {len(schedule.live)} UAVs flying")
    if record:
        track.add(schedule.tick, states, ~removed & (states[:, m.STATUS] != m.STATUS_FINISHED),
                  nb_count, WARP)
    return BatchResult(states, track, schedule, time.perf_counter() - started, stepped, arrivals)


def _warp_window(g, states, active, nb_ids, nb_req, nb_count, args):
    """Optimistic window: each UAV steps until the window ends or it meets an event; the
    swarm's state after every step is kept so that the schedule can roll back."""
    snapshots = {g.tick: states.copy()}
    running = active.copy()
    reached = np.full(states.shape[0], g.tick)
    acks = {}
    nxt = np.empty_like(states)
    for tick in range(g.tick, g.tick + g.window):
        step_all(states, nxt, tick, WARP, nb_ids, nb_req, nb_count, running, *args)
        states = nxt.copy()
        for u in np.flatnonzero(running):
            reached[u] = tick + 1
            flags = ack_flags(states[u, m.EVENTS])
            if warp_stops(flags) or tick + 1 == g.tick + g.window:
                acks[int(u)] = Ack(tick + 1, flags, int(states[u, m.TURNS]))
                running[u] = False
        snapshots[tick + 1] = states.copy()
        if not running.any():
            break
    return states, acks, snapshots
