"""One UAV agent's protocol logic, without ROS: grants from the clock, the neighbours' states
it has received, rollback, and the step. The node (agent_node.py) only moves messages.

The agent knows only what its neighbours' state messages tell it: their positions and the
ids and positions of their own neighbours (2-hop discovery). It steps with model.neighbourhood
and model.step, exactly as the batch engine does for every UAV."""
from dataclasses import dataclass

import numpy as np

from sim_clock.protocol import MAX_EPOCHS_AHEAD, MAX_WINDOW_STEPS, ack_flags, warp_stops
from sim_clock.schedule import Ack, Grant

from . import model as m
from .revision import switch_state
from .swarm import SwarmSetup

EMPTY_POS = np.zeros((m.MAX_NEIGHBOURS, 3))
EMPTY_IDS = np.zeros((m.MAX_NEIGHBOURS, m.MAX_NEIGHBOURS), dtype=np.int64)
EMPTY_COUNT = np.zeros(m.MAX_NEIGHBOURS, dtype=np.int64)
EMPTY_CARRIED = np.zeros((m.MAX_NEIGHBOURS, m.MAX_NEIGHBOURS, 3))


@dataclass
class NeighbourState:
    """What one neighbour's UavState says (only the fields the model reads)."""
    position: tuple                 # (x, y, z)
    carried_ids: np.ndarray         # (k,) int64: that neighbour's own neighbours
    carried_pos: np.ndarray         # (k, 3)


@dataclass
class Published:
    """A state to publish: this agent at `tick`, carrying its neighbourhood."""
    tick: int
    state: np.ndarray
    nb_ids: np.ndarray
    carried_pos: np.ndarray


class AgentCore:
    """decode(payload) -> NeighbourState turns a received payload into what the model reads;
    it runs only for the states a step actually uses (most warp states never are)."""

    def __init__(self, uav: int, setup: SwarmSetup, decode=lambda payload: payload):
        self.uav = uav
        self.setup = setup
        self.route, self.n_route = setup.route_of(uav)
        self.ref = setup.ref_of(uav)
        self.state = setup.states[uav].copy()
        self.nb_ids = setup.nb_ids[uav].copy()
        self.nb_req = setup.nb_req[uav].copy()
        self.nb_count = int(setup.nb_count[uav])
        self.carried_pos = setup.carried_pos[uav].copy()
        self.tick = 0
        self.epoch = 0
        self.history = {0: self._snapshot()}
        self.removed = np.zeros(setup.num_uavs, dtype=np.bool_)
        self.rollback_at = {}           # epoch -> tick it rolled back to
        self.inbox = {}                 # (uav, tick) -> (epoch, payload)
        self.decode = decode
        self.floor = 0                  # no rollback can go before this tick
        self.grant = None               # the grant being served
        self._new = None                # (ids, req, count) chosen for the pending sync step
        self.done = False
        self.subswarm = int(setup.subswarm[uav])
        self._same = setup.formation.sameSubswarmNeighbours
        self._subswarm_all = setup.subswarm.astype(np.int64)
        self.rejected = {}              # reason -> neighbour states dropped as bogus
        self.stale = 0                  # states older than any step or rollback can need
        self.switched = []              # (revision number, tick) of each plan revision taken

    # --- state of this agent -------------------------------------------------------------
    def _snapshot(self):
        return (self.state.copy(), self.nb_ids.copy(), self.nb_req.copy(), self.nb_count,
                self.carried_pos.copy())

    def _restore(self, tick):
        state, ids, req, count, carried = self.history[tick]
        self.state, self.nb_ids, self.nb_req = state.copy(), ids.copy(), req.copy()
        self.nb_count, self.carried_pos = count, carried.copy()
        self.tick = tick

    def current(self) -> Published:
        return Published(self.tick, self.state.copy(), self.nb_ids[: self.nb_count].copy(),
                         self.carried_pos[: self.nb_count].copy())

    @property
    def finished(self) -> bool:
        return self.state[m.STATUS] == m.STATUS_FINISHED

    def wanted(self) -> list:
        """UAVs whose state topics this agent must be subscribed to now (at most 13)."""
        if self._new is not None:
            ids, _, count = self._new
        else:
            ids, count = self.nb_ids, self.nb_count
        return [int(u) for u in ids[:count] if not self.removed[u]]

    def missing(self) -> list:
        """Neighbours whose state at the granted tick the pending step still lacks."""
        g = self.grant
        if g is None or g.mode == m.MODE_WARP:
            return []
        out = []
        for u in self.wanted():
            entry = self.inbox.get((u, g.tick))
            if entry is None or not self._valid(entry[0], g.tick):
                out.append(u)
        return out

    # --- input ------------------------------------------------------------------------------
    def receive(self, uav: int, tick: int, epoch: int, payload):
        """Keep a neighbour's state for the steps that need it. Returns why it was dropped as
        bogus (a tick beyond the longest window, an epoch beyond any grant not yet delivered),
        None when kept or merely stale (a late delivery, a history replay)."""
        why = None
        if tick > self.floor + 2 * MAX_WINDOW_STEPS:
            why = "tick beyond any window"
        elif epoch > self.epoch + MAX_EPOCHS_AHEAD:
            why = "epoch beyond any grant"
        if why:
            return self.reject(why)
        if tick < self.floor:
            self.stale += 1             # older than anything a step or rollback can need
            return None
        key = (uav, tick)
        old = self.inbox.get(key)
        # the first state of an epoch stays: a writer sends one state per tick and epoch (a
        # replay is the same bytes), so a second, different one is a forgery
        if old is None or epoch > old[0]:
            self.inbox[key] = (epoch, payload)

    def reject(self, why: str) -> str:
        self.rejected[why] = self.rejected.get(why, 0) + 1
        return why

    def _valid(self, epoch: int, tick: int) -> bool:
        if epoch == self.epoch:
            return True
        if epoch > self.epoch:
            return False
        return all(tick <= self.rollback_at[e] for e in range(epoch + 1, self.epoch + 1))

    def _states_at(self, ids, tick):
        """Neighbour states at `tick` for ids, or None while one is missing."""
        out = []
        for u in ids:
            entry = self.inbox.get((int(u), tick))
            if entry is None or not self._valid(entry[0], tick):
                return None
            out.append(entry[1])
        return [self.decode(payload) for payload in out]

    def start(self, grant: Grant):
        """Take a grant from the clock; the caller then calls advance()."""
        if grant.epoch > self.epoch:
            for e in range(self.epoch + 1, grant.epoch + 1):
                self.rollback_at[e] = grant.tick
            self.epoch = grant.epoch
            if grant.tick in self.history and grant.tick <= self.tick:
                self._restore(grant.tick)
        for u in grant.removed:
            self.removed[u] = True
        if self.removed[self.uav]:
            self.done = True
            self.grant = None
            return
        if grant.tick != self.tick:
            self.grant = None            # stale or duplicate grant
            return
        self.grant = grant
        self.floor = grant.tick
        self._new = None
        for t in [t for t in self.history if t < grant.tick]:
            del self.history[t]
        for key in [k for k in self.inbox if k[1] < grant.tick]:
            del self.inbox[key]

    def switch(self, setup: SwarmSetup, revision) -> None:
        """Take a plan revision (revision.Revision, with `setup` = revision.revise of the set-up
        flown so far) when the grant of its tick starts, before advance(): no window spans a
        checkpoint tick, so no rollback reaches back past the switch."""
        if any(number == revision.number for number, _ in self.switched):
            return                          # the same grant again (a new epoch after a loss)
        if self.tick != revision.tick:
            raise ValueError(f"uav {self.uav}: revision {revision.number} is for tick {revision.tick}, "
                             f"the agent is at tick {self.tick}")
        self.setup = setup
        self.route, self.n_route = setup.route_of(self.uav)
        self.ref = setup.ref_of(self.uav)
        switch_state(self.state, self.subswarm, revision)
        self.history[self.tick] = self._snapshot()
        self.switched.append((revision.number, self.tick))

    # --- stepping ---------------------------------------------------------------------------
    def advance(self):
        """Serve the current grant as far as the received states allow. Returns
        (states to publish, Ack) when the grant is served, None while waiting."""
        g = self.grant
        if g is None:
            return None
        if g.mode == m.MODE_WARP:
            return self._warp(g)
        return self._sync_step(g)

    def _warp(self, g):
        published = []
        out = np.empty(m.STATE_SIZE)
        flags = 0
        for _ in range(g.window):
            m.step(self.state, EMPTY_POS, self.nb_req, EMPTY_POS, 0, m.MODE_WARP, self.route,
                   self.n_route, self.ref, self.tick, self.setup.params, self.setup.terrain, out)
            self.state, out = out, self.state
            self.tick += 1
            self.history[self.tick] = self._snapshot()
            published.append(self.current())
            flags = ack_flags(self.state[m.EVENTS])
            if warp_stops(flags):
                break
        return self._served(published, flags)

    def _sync_step(self, g):
        tick = g.tick
        if self._new is None:
            if g.mode == m.MODE_SYNC:
                live = [u for u in self.nb_ids[: self.nb_count] if not self.removed[u]]
                got = self._states_at(live, tick)
                if got is None:
                    return None
                by_id = dict(zip(live, got))
                k = self.nb_count
                nb_pos = np.zeros((m.MAX_NEIGHBOURS, 3))
                c_ids = np.zeros((m.MAX_NEIGHBOURS, m.MAX_NEIGHBOURS), dtype=np.int64)
                c_count = np.zeros(m.MAX_NEIGHBOURS, dtype=np.int64)
                c_pos = np.zeros((m.MAX_NEIGHBOURS, m.MAX_NEIGHBOURS, 3))
                for j in range(k):
                    entry = by_id.get(self.nb_ids[j])
                    if entry is None:
                        continue                 # removed: collect_candidates skips it
                    nb_pos[j] = entry.position
                    m.carry(j, entry.carried_ids, np.ascontiguousarray(entry.carried_pos, dtype=np.float64),
                            len(entry.carried_ids), c_ids, c_count, c_pos)
            else:                                # TURN_SYNC: the neighbourhood stays fixed
                nb_pos, c_ids, c_count, c_pos = EMPTY_POS, EMPTY_IDS, EMPTY_COUNT, EMPTY_CARRIED
            ids = np.full(m.MAX_NEIGHBOURS, -1, dtype=np.int64)
            req = np.zeros(m.MAX_NEIGHBOURS)
            count = m.neighbourhood(self.uav, self.state, g.mode, self.nb_ids, self.nb_req,
                                    self.nb_count, nb_pos, c_ids, c_count, c_pos, self.removed,
                                    self._subswarm_all, self._same, self.setup.params, ids, req)
            self._new = (ids, req, count)
        ids, req, count = self._new
        got = self._states_at(ids[:count], tick)
        if got is None:
            return None
        positions = np.zeros((m.MAX_NEIGHBOURS, 3))
        for j, entry in enumerate(got):
            positions[j] = entry.position
        slots = np.zeros((m.MAX_NEIGHBOURS, 3))
        m.neighbour_slots(self.setup.states, ids, count, self._subswarm_all, self.subswarm, slots)
        out = np.empty(m.STATE_SIZE)
        m.step(self.state, positions, req, slots, count, g.mode, self.route, self.n_route,
               self.ref, tick, self.setup.params, self.setup.terrain, out)
        self.state = out
        self.nb_ids, self.nb_req, self.nb_count = ids, req, count
        self.carried_pos = positions
        self._new = None
        self.tick += 1
        self.history[self.tick] = self._snapshot()
        return self._served([self.current()], ack_flags(self.state[m.EVENTS]))

    def _served(self, published, flags):
        self.grant = None
        return published, Ack(self.tick, flags, int(self.state[m.TURNS]))


def warm_up(setup: SwarmSetup) -> None:
    """Compile the model's kernels (numba) before the agents report ready: a first SYNC step
    that compiles for seconds would look like a lost agent to the sim clock."""
    core = AgentCore(0, setup)
    ids = np.full(m.MAX_NEIGHBOURS, -1, dtype=np.int64)
    req = np.zeros(m.MAX_NEIGHBOURS)
    for mode in (m.MODE_SYNC, m.MODE_TURN_SYNC):
        m.neighbourhood(0, core.state, mode, core.nb_ids, core.nb_req, core.nb_count, EMPTY_POS,
                        EMPTY_IDS, EMPTY_COUNT, EMPTY_CARRIED, core.removed, core._subswarm_all,
                        core._same, setup.params, ids, req)
    m.carry(0, np.zeros(1, dtype=np.int64), np.zeros((1, 3)), 1, EMPTY_IDS.copy(), EMPTY_COUNT.copy(),
            EMPTY_CARRIED.copy())
    m.neighbour_slots(setup.states, core.nb_ids, core.nb_count, core._subswarm_all, core.subswarm,
                      np.zeros((m.MAX_NEIGHBOURS, 3)))
    out = np.empty(m.STATE_SIZE)
    for mode in (m.MODE_WARP, m.MODE_SYNC):
        m.step(core.state, EMPTY_POS, core.nb_req, EMPTY_POS, core.nb_count, mode, core.route,
               core.n_route, core.ref, 0, setup.params, setup.terrain, out)
