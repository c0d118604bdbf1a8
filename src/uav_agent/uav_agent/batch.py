"""The batch engine: every UAV in arrays, the same step function and the same discovery rule
as the agent nodes, the same schedule as the sim clock; deterministic. Discovery "local" is
the agents' rule (neighbours and their neighbours); "oracle" gives every UAV global knowledge
(Kadrovach's model) and exists for comparison only."""
import time
from dataclasses import dataclass, field

import numba as nb
import numpy as np

from sim_clock.protocol import ALL_FLAGS, TURN_SYNC, WARP, cuts_window, steps, warp_stops
from sim_clock.schedule import Schedule

from . import model as m
from .revision import revise, switch_states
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
    steps: int                  # simulation steps the swarm advanced
    uav_steps: int              # UAV-steps advanced: each step times the UAVs it stepped
    arrival_ticks: dict         # uav -> ticks at which it passed turn waypoints / finished
    profile_s: dict             # wall time spent in discovery, steps, and the rest (schedule, recording)
    setup: SwarmSetup = None    # the set-up flown at the end (after every revision)
    revisions: list = field(default_factory=list)   # revision.Revision applied, in order


@dataclass
class Checkpoint:
    """What an in-flight monitor decides at a checkpoint tick: UAVs to remove (lost) and a
    plan revision in force from this tick (or None)."""
    lost: list = field(default_factory=list)
    revision: object = None


@nb.njit(cache=True)
def neighbour_positions(states, ids, count, out):
    """out[:count] = the positions in `states` of the UAVs ids[:count]."""
    for j in range(count):
        u = ids[j]
        out[j, 0] = states[u, m.X]
        out[j, 1] = states[u, m.Y]
        out[j, 2] = states[u, m.Z]


CHUNKS = 64      # UAVs are stepped in this many chunks, spread over the cores (prange)


@nb.njit(cache=True, parallel=True)
def discover_all(states, mode, nb_ids, nb_req, nb_count, carried_pos, removed, subswarm,
                 same_subswarm, params, active, out_ids, out_req, out_count):
    """model.neighbourhood for every active UAV, each fed its neighbours' states at this tick.
    Each UAV writes only its own rows, so the parallel run equals the serial one bit for bit."""
    n = states.shape[0]
    k13 = m.MAX_NEIGHBOURS
    for c in nb.prange(CHUNKS):
        nb_pos = np.empty((k13, 3))
        c_ids = np.empty((k13, k13), dtype=np.int64)
        c_count = np.empty(k13, dtype=np.int64)
        c_pos = np.empty((k13, k13, 3))
        for i in range(c * n // CHUNKS, (c + 1) * n // CHUNKS):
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


@nb.njit(cache=True, parallel=True)
def step_all(states, out, tick, mode, nb_ids, nb_req, nb_count, active, routes, route_len, refs,
             ref_len, subswarm, params, terrain):
    """model.step for every active UAV with its neighbours' positions in `states` (and their
    slots, which the plan gave them: every state keeps its own). Inactive UAVs keep their
    state with no events. Each UAV writes only its own row: parallel equals serial."""
    n = states.shape[0]
    for c in nb.prange(CHUNKS):
        nb_pos = np.empty((m.MAX_NEIGHBOURS, 3))
        nb_slot = np.empty((m.MAX_NEIGHBOURS, 3))
        for i in range(c * n // CHUNKS, (c + 1) * n // CHUNKS):
            if not active[i]:
                for q in range(m.STATE_SIZE):
                    out[i, q] = states[i, q]
                out[i, m.EVENTS] = 0.0
                continue
            neighbour_positions(states, nb_ids[i], nb_count[i], nb_pos)
            s = subswarm[i]
            m.neighbour_slots(states, nb_ids[i], nb_count[i], subswarm, s, nb_slot)
            m.step(states[i], nb_pos, nb_req[i], nb_slot, nb_count[i], mode, routes[s],
                   route_len[s], refs[s, : ref_len[s]], tick, params, terrain, out[i])


@nb.njit(cache=True)
def step_flags(states, uavs):
    """The ack flags (protocol.ack_flags) of the last step of each UAV in `uavs`."""
    out = np.empty(uavs.shape[0], dtype=np.int64)
    for k in range(uavs.shape[0]):
        out[k] = np.int64(states[uavs[k], m.EVENTS]) & ALL_FLAGS
    return out


def make_schedule(setup: SwarmSetup, end_tick: int, optimistic: bool) -> Schedule:
    f = setup.formation
    dt = f.simTimeInterval
    schedule = Schedule(steps(f.syncPeriod, dt), steps(f.syncDuration, dt), end_tick, optimistic)
    schedule.add_agents(setup.subswarm)
    return schedule


def checkpoint_steps(formation) -> int:
    """Steps between in-flight checkpoints: the scheduled syncs, where every schedule (lock-step
    or warp windows) starts a grant, so a monitor sees the same states in both."""
    return steps(formation.syncPeriod, formation.simTimeInterval)


def run_batch(setup: SwarmSetup, duration_s: float, optimistic=False, discovery="local",
              record=True, progress=None, checkpoint=None) -> BatchResult:
    """Simulate duration_s seconds. optimistic=True runs the warp windows of the optimistic
    schedule with rollback (whole-swarm snapshots), which must not change any trajectory.
    checkpoint(tick, states, flying, setup) -> Checkpoint, if given, is asked at every
    checkpoint tick (checkpoint_steps) after take-off: its lost UAVs are removed from that
    tick, its revision is applied at that tick (revision.revise, revision.switch_states)."""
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
    spent = {"discover": 0.0, "step": 0.0}
    stepped = uav_steps = 0
    last_report = started
    period = checkpoint_steps(f)
    revisions = []
    checked = -1
    while not schedule.done:
        if checkpoint is not None and schedule.tick % period == 0 and schedule.tick > max(checked, 0):
            checked = schedule.tick
            flying = ~removed & (states[:, m.STATUS] != m.STATUS_FINISHED)
            decided = checkpoint(checked, states, flying, setup)
            for uav in decided.lost:
                schedule.remove(int(uav))
            if decided.revision is not None:
                setup = revise(setup, decided.revision)
                switch_states(states, setup, decided.revision)
                revisions.append(decided.revision)
                args = (setup.routes, setup.route_len, setup.refs, setup.ref_len, subswarm, setup.params,
                        setup.terrain)
        g = schedule.grant()
        for uav in g.removed:
            removed[uav] = True
        active = ~removed
        if record:
            track.add(g.tick, states, active & (states[:, m.STATUS] != m.STATUS_FINISHED),
                      nb_count, g.mode)
        t0 = time.perf_counter()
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
            gather_positions(states, nb_ids, nb_count, carried)
        t1 = time.perf_counter()
        if g.window == 1:
            step_all(states, nxt, g.tick, g.mode, nb_ids, nb_req, nb_count, active, *args)
            states, nxt = nxt, states
            uavs = np.flatnonzero(active)
            acks = (uavs, np.full(len(uavs), g.tick + 1), step_flags(states, uavs),
                    states[uavs, m.TURNS].astype(np.int64))
        else:
            states, nxt, acks = _warp_window(g, states, nxt, active, nb_ids, nb_req, nb_count, args)
        spent["discover"] += t1 - t0
        spent["step"] += time.perf_counter() - t1
        outcome = schedule.complete_arrays(*acks)
        stepped += outcome.next_tick - g.tick
        uav_steps += (outcome.next_tick - g.tick) * len(acks[0])
        uavs, reached, flags, _ = acks
        for k in np.flatnonzero((flags != 0) & (reached <= outcome.next_tick)):
            arrivals.setdefault(int(uavs[k]), []).append((int(reached[k]), int(flags[k])))
        if progress and time.perf_counter() - last_report > 5.0:
            last_report = time.perf_counter()
            progress(f"batch: sim time {outcome.next_tick * f.simTimeInterval:.1f} s of "
                     f"{duration_s:.0f} s, {len(schedule.live)} UAVs flying")
    if record:
        track.add(schedule.tick, states, ~removed & (states[:, m.STATUS] != m.STATUS_FINISHED),
                  nb_count, WARP)
    wall = time.perf_counter() - started
    spent["other"] = wall - spent["discover"] - spent["step"]
    return BatchResult(states, track, schedule, wall, stepped, uav_steps, arrivals, spent, setup, revisions)


def _warp_window(g, states, nxt, active, nb_ids, nb_req, nb_count, args):
    """Optimistic window: each UAV steps until the window ends or it meets an event. The
    earliest stop flag is where the schedule cuts the window (every agent past it rolls back
    to it), so the batch engine stops the whole swarm there instead of computing steps it
    would undo and keeping a snapshot per step: the UAVs still flying ack "past the cut"
    (reached = cut + 1, no flags), which is all the schedule reads of an agent that went
    past. Returns (states, spare buffer, acks as arrays for Schedule.complete_arrays)."""
    n = states.shape[0]
    running = active.copy()
    reached = np.full(n, g.tick, dtype=np.int64)
    flags = np.zeros(n, dtype=np.int64)
    turns = states[:, m.TURNS].astype(np.int64)
    end = g.tick + g.window
    for tick in range(g.tick, end):
        step_all(states, nxt, tick, WARP, nb_ids, nb_req, nb_count, running, *args)
        states, nxt = nxt, states
        uavs = np.flatnonzero(running)
        step = step_flags(states, uavs)
        reached[uavs], flags[uavs] = tick + 1, step
        turns[uavs] = states[uavs, m.TURNS]
        running[uavs[warp_stops(step)]] = False      # an agent ends its window at any event
        if cuts_window(step).any() and tick + 1 < end:
            reached[running] = tick + 2       # they would fly on and be rolled back to here
            break
        if not running.any():
            break
    uavs = np.flatnonzero(active)
    return states, nxt, (uavs, reached[uavs], flags[uavs], turns[uavs])
