"""The swarm decides in flight by consensus among its sub-swarms' leads (no ROS), with no
router on the ground: the same checkpoints, events and plan revisions as the central
re-planner (router.inflight), but each decision taken by the leads from what they know.

- The world (router.monitor: attrition, pop-up threats, targets found, scripted losses)
  runs apart from the decision; each event is told only to the sub-swarm that perceives it:
  the one that found the target, entered the threat's ring, passed its target, lost UAVs.
  Nobody is told that a sub-swarm is gone: its silence says so.
- Each live lead (its sub-swarm's lowest surviving UAV) knows the targets known at take-off,
  what its own sub-swarm perceived and what the others told it over the radio (the channel
  model of the mission's `comms:`: range, line of sight over the terrain, loss, delay,
  relays). At every checkpoint each lead sends a beacon (its knowledge and its route). Over
  terrain the links come and go, so silence alone says little: a lead takes a peer for gone
  when it has missed the peer's beacon at `silence_checkpoints` checkpoints where it expected
  it (it knows the peer's route in force, so where the peer should be, and the link from there
  to itself, direct or through the ground station, was open), or (with `forget_checkpoints`)
  has not heard of it at all for that many checkpoints.
- When a lead learns something that changes the allocation (a target found, a threat
  revealed, a lead gone, a peer back in touch that flies to one of its targets, the first
  checkpoint of a mission with search areas), the live
  leads run CBBA (router.cbba) over the channel until settled; what they know rides on their
  messages. The allocation is in force from the first checkpoint after the rounds it took
  (comms.round_s each); every lead then plans its own route from where its reference will be
  then, with the planner's code on board (router.replan: the same route planning, endurance
  and risk trims as the central re-planner), and its sub-swarm switches at that tick.

Each lead's decision is logged with its inputs (what it perceived, whom it heard in which
round), so that information_violations() can check that no decision used what its lead did
not perceive or receive."""
import math
from dataclasses import dataclass, field

import numpy as np

from uav_agent import model as m
from uav_agent.channel import GROUND, Channel, line_of_sight
from uav_agent.revision import reference_pose

from .cbba import Bidder, Lead, Tasks
from .consensus import run_auction, settle_bound
from .decider import Decider, Decision
from .inflight import crosses, route_ahead, turn_radius
from .replan import ROUTE_STRETCH, Fleet, Replanned, replan, revision_of
from .retask import DROP_UNREACHABLE

AUCTION_MAX_ROUNDS = 400     # an auction not settled by then is taken as it stands
BEACON_DRAWS, AUCTION_DRAWS = 1, 2   # the channel's draw keys of the beacons and the auctions
GROUND_MAST_M = 10.0          # the ground station's antenna above the depot
PERCEIVED = ("reached", "target_found", "area_searched", "threat_revealed")


@dataclass
class Knowledge:
    """What one lead knows, and where it learned each piece (for the information check)."""
    subswarm: int
    # target id -> provenance: "takeoff", ("perceived", tick) or ("told", peer, channel key, round)
    known: dict = field(default_factory=dict)
    reached: dict = field(default_factory=dict)    # target id -> sub-swarm that reached it
    threats: dict = field(default_factory=dict)    # threat index -> provenance
    searched: set = field(default_factory=set)     # search areas searched
    heard: dict = field(default_factory=dict)      # peer -> tick it was last heard of
    routes: dict = field(default_factory=dict)     # peer -> its route (target ids) as last told
    told: list = field(default_factory=list)       # (channel key, round, peer) of every message it took in

    def digest(self) -> dict:
        return dict(known=sorted(self.known), reached=dict(self.reached), threats=sorted(self.threats),
                    searched=sorted(self.searched), routes={k: list(v) for k, v in self.routes.items()})

    def merge(self, peer, digest, key, round_):
        """Take in what `peer` told in the exchange `key` ((stream, tick): the channel's key of
        a beacon or an auction), arriving in round `round_` (returns whether anything new came)."""
        self.told.append((key, round_, peer))
        self.heard[peer] = key[1]
        new = False
        for t in digest["known"]:
            if t not in self.known:
                self.known[t] = ("told", peer, key, round_)
                new = True
        for k in digest["threats"]:
            if k not in self.threats:
                self.threats[k] = ("told", peer, key, round_)
                new = True
        for t, s in digest["reached"].items():
            self.reached.setdefault(int(t), int(s))
        self.searched |= set(digest["searched"])
        for k, route in digest["routes"].items():
            if int(k) != self.subswarm:
                self.routes[int(k)] = list(route)
        return new


def repeat_rounds(loss) -> int:
    """Rounds a lead sends a change again on links that lose `loss` of their messages: enough
    that a change is lost on a link with odds of 1 % at most."""
    return 0 if loss <= 0.0 else max(0, math.ceil(math.log(0.01) / math.log(loss)) - 1)


def aloft(setup, s, tick) -> tuple:
    """(x, y, z): sub-swarm s's reference at `tick` at the formation's altitude over the terrain."""
    x, y, _ = reference_pose(setup, s, tick)
    return x, y, float(m.ground(setup.terrain, setup.params, x, y)) + setup.formation.swarmAltitude


class Gossip:
    """run_auction's gossip: every message carries its sender's knowledge; a receiver's lead
    may bid on the open targets and areas it then knows."""

    def __init__(self, consensus, tick):
        self.c, self.tick = consensus, tick

    def payload(self, agent):
        return self.c.knowledge[agent].digest()

    def merge(self, receiver, sender, round_, payload):
        self.c.knowledge[receiver].merge(sender, payload, (AUCTION_DRAWS, self.tick), round_)
        return self.c.eligible(receiver)


class Consensus(Decider):
    """The consensus decider: decide(tick, flying, setup) as router.inflight.InFlight's, so the
    batch engine and the graph fly it alike. monitor: the world (router.monitor.Monitor);
    serving: sub-swarm -> target ids of the take-off plan; paths_for(known threats) -> the
    planner's paths (the code each lead runs on board); comms: uav_agent.channel.Comms;
    elevation (rows x cols) and grid: the terrain the links' line of sight is over."""

    def __init__(self, mission, monitor, serving, paths_for, cell_size, comms, elevation, grid, replanning=True,
                 progress=None, exposure_for=None, avoid_margin_m=0.0, full_broadcast=False, silence_checkpoints=2,
                 forget_checkpoints=None):
        super().__init__(mission, monitor, serving)
        self.paths_for, self.cell_size = paths_for, cell_size
        self.comms = comms
        los = (lambda a, b: line_of_sight(elevation, grid, a, b)) if comms.line_of_sight else None
        self.channel = Channel(comms, los)
        self.replanning, self.progress = replanning, progress
        self.exposure_for, self.avoid_margin_m = exposure_for, avoid_margin_m
        self.full_broadcast, self.silence, self.forget = full_broadcast, silence_checkpoints, forget_checkpoints
        self.gone_at = {0: set()}         # history tick -> the sub-swarms gone then (the world's truth: the record's)
        self.pending = None               # (tick, Revision, changed, auction record) decided, not yet in force
        self.auctions = []                # a record per auction
        self.decisions = []               # a record per lead decision (its inputs, for the information check)
        self.search_planned = False
        self.told_gone = set()            # the sub-swarms gone the revisions in force say so of
        takeoff = {int(t): "takeoff" for t in np.flatnonzero(~mission.hidden)}
        threats = {int(k): "takeoff" for k in monitor.known_threats}
        self.knowledge = {s: Knowledge(s, dict(takeoff), {}, dict(threats), heard={p: 0 for p in serving if p != s})
                          for s in serving}
        self.presumed = {s: set() for s in serving}     # peers each lead takes for gone (their silence)
        self.missed = {s: {p: 0 for p in serving if p != s} for s in serving}  # beacons expected, not heard
        self.overlaps = {s: set() for s in serving}     # (peer, target) both fly to, as each lead found
        self.last_auctioned = {s: (set(takeoff), set(threats), set()) for s in serving}

    # --- what each lead knows -------------------------------------------------------------------
    def eligible(self, s) -> set:
        """Task indices lead s may bid on: the targets it knows open, the areas not searched."""
        k = self.knowledge[s]
        targets = {t for t in k.known if t not in k.reached and t not in self._unreachable}
        areas = {self.n_targets + a for a in range(len(self.monitor.world.search_areas))
                 if a not in k.searched and self._area_safe(s, a)}
        return targets | areas

    @property
    def _unreachable(self):
        return {t for t, why in self.dropped.items() if why == DROP_UNREACHABLE}

    def _area_safe(self, s, a):
        from .inflight import in_kill_reach
        w = self.monitor.world
        centre = w.search_areas[a:a + 1, :2]
        return not any(in_kill_reach(w.threats[k], centre, self.avoid_margin_m)[0] for k in self.knowledge[s].threats)

    def _perceive(self, happened, live, tick):
        """Each event told to the sub-swarm that perceived it, if it still flies."""
        for h in happened:
            s = h.subswarm
            if s not in live or h.kind not in PERCEIVED:
                continue
            k = self.knowledge[s]
            if h.kind == "reached":
                k.reached[h.target] = s
            elif h.kind == "target_found":
                k.known.setdefault(h.target, ("perceived", tick))
            elif h.kind == "area_searched":
                k.searched.add(h.area)
            elif h.kind == "threat_revealed":
                k.threats.setdefault(h.threat, ("perceived", tick))

    # --- positions on the radio -----------------------------------------------------------------
    def positions(self, setup, live, tick) -> dict:
        """node -> (x, y, z) of every live lead (its sub-swarm's reference at the formation's
        altitude) and of the ground station (the depot's mast)."""
        out = {s: aloft(setup, s, tick) for s in live}
        if self.comms.ground_station:
            dx, dy = self.mission.depot
            out[GROUND] = (dx, dy, float(m.ground(setup.terrain, setup.params, dx, dy)) + GROUND_MAST_M)
        return out

    def _beacons(self, live, positions, tick, setup):
        """Every live lead tells its knowledge and route once (relayed, lossy); each lead
        counts the beacons it expected and missed, and takes a peer for gone (or back, when it
        hears of it again) by the rule of the module's docstring."""
        for s in sorted(live):
            digest = self.knowledge[s].digest()
            digest["routes"][s] = list(self.nodes.get(s, []))
            for receiver, at in self.channel.deliver(0, s, positions, key=(BEACON_DRAWS, tick)).items():
                if receiver in live:
                    self.knowledge[receiver].merge(s, digest, (BEACON_DRAWS, tick), at)
        period = self.monitor.period
        for s in sorted(live):
            k = self.knowledge[s]
            for p in k.heard:
                if k.heard[p] == tick:
                    self.missed[s][p] = 0
                elif self._expects(s, p, positions, setup, tick):
                    self.missed[s][p] += 1
            self.presumed[s] = {p for p in k.heard if self.missed[s][p] >= self.silence
                                or (self.forget is not None and tick - k.heard[p] > self.forget * period)}

    def _expects(self, s, p, positions, setup, tick) -> bool:
        """Whether lead s expected peer p's beacon now: it knows p's route in force (as p last
        told it), and the link from where p should be on it to s is open."""
        if self.knowledge[s].routes.get(p) != self.nodes.get(p):
            return False
        nodes = {s: positions[s], p: aloft(setup, p, tick)}
        if GROUND in positions and self.comms.relay:
            nodes[GROUND] = positions[GROUND]       # the ground station relays, where it is known to be
        links = self.channel.links(nodes)
        return p in links[s] or (GROUND in nodes and p in links[GROUND] and s in links[GROUND])

    # --- the decision ---------------------------------------------------------------------------
    def decide(self, tick, flying, setup, declared=()) -> Decision:
        monitor = self.monitor
        happened = monitor.check(tick, setup, flying, self.serving)
        lost, still, live = self.losses(happened, flying, setup, declared)
        self.gone |= set(self.knowledge) - live
        self._perceive(happened, live, tick)
        revision = None
        if self.pending is not None and self.pending[0] == tick:
            revision = self._in_force(tick, setup, live, still)
        positions = self.positions(setup, live, tick)
        self._beacons(live, positions, tick, setup)
        # a revision taking force now moves the references: the next auction plans from them
        if not self.replanning or self.pending is not None or revision is not None or not live:
            return Decision(lost, revision, happened)
        causes = set()
        for s in sorted(live):
            k = self.knowledge[s]
            known, threats, presumed = self.last_auctioned[s]
            if set(k.known) - known:
                causes.add("target_found")
            if set(k.threats) - threats:
                causes.add("threat_revealed")
            if self.presumed[s] - presumed:
                causes.add("subswarm_gone")
            # two leads back in touch that both fly to a target (their views split while apart)
            overlap = {(p, t) for p, route in k.routes.items() if k.heard.get(p) == tick
                       for t in set(route) & set(self._ahead(s)) if t not in k.reached}
            if overlap - self.overlaps[s]:
                causes.add("conflict")
            self.overlaps[s] |= overlap
        if not self.search_planned and len(monitor.world.search_areas):
            causes.add("search")
        self.search_planned = True
        if not causes:
            return Decision(lost, revision, happened)
        self._auction(tick, setup, live, positions, sorted(causes))
        return Decision(lost, revision, happened)

    def _auction(self, tick, setup, live, positions, causes):
        """The live leads agree on who serves which open target (CBBA over the channel, what
        they know riding on their messages); the allocation is in force from the first
        checkpoint after the rounds it took."""
        f, mission = setup.formation, self.mission
        xy, value, demand = self.node_table()
        tasks = Tasks(np.arange(len(xy)), xy, value, demand)
        bidders = []
        for s in sorted(live):
            cruise = setup.timing.cruise[s] if setup.timing is not None else f.uavSpeed
            endurance = mission.endurance_s - tick * f.simTimeInterval
            x, y, _ = reference_pose(setup, s, tick)
            bidders.append(Bidder(s, (x, y), tuple(mission.depot), mission.capacity - self._served(s),
                                  endurance * cruise / ROUTE_STRETCH if math.isfinite(endurance) else math.inf))
        leads = {}
        for b in bidders:
            s = b.agent
            # the peers it bids against: those it does not take for gone; their routes as last
            # heard of are their claims (no in-auction timeout: the beacons tell who is gone)
            view = tuple(sorted({s} | (set(self.knowledge) - self.presumed[s])))
            leads[s] = Lead(b, tasks, view, silence_rounds=AUCTION_MAX_ROUNDS, wait_for_news=False,
                            repeat_rounds=repeat_rounds(self.comms.loss))
            leads[s].eligible = self.eligible(s)
            k = self.knowledge[s]
            leads[s].claim_prior({t: p for p, route in k.routes.items() if p in view
                                  for t in route if t in leads[s].eligible})
        gossip = Gossip(self, tick)
        record = dict(tick=tick, causes=causes, leads=sorted(live), diameter=self.channel.diameter(positions))
        auction = run_auction(leads, self.channel, positions, max_rounds=AUCTION_MAX_ROUNDS,
                              settle_rounds=settle_bound(len(self.knowledge)), full_broadcast=self.full_broadcast, gossip=gossip,
                              key=(AUCTION_DRAWS, tick))
        for s in live:
            k = self.knowledge[s]
            self.last_auctioned[s] = (set(k.known), set(k.threats), set(self.presumed[s]))
        rounds_ticks = int(math.ceil(auction.rounds * self.comms.round_s / f.simTimeInterval))
        period = self.monitor.period
        apply = ((tick + max(rounds_ticks, 1) + period - 1) // period) * period
        record.update(rounds=auction.rounds, converged=auction.converged, settled=auction.settled,
                      messages=auction.messages, delivered=auction.delivered, conflicts=auction.conflicts, apply_tick=apply,
                      routes={s: list(r) for s, r in auction.routes.items()})
        self.auctions.append(record)
        self.pending = (apply, {s: list(r) for s, r in auction.routes.items()}, causes)
        if self.progress:
            self.progress(f"auction at {tick * f.simTimeInterval:.0f} s ({'+'.join(causes)}): {auction.rounds} rounds, "
                          f"{auction.messages} messages, routes {record['routes']}; in force at "
                          f"{apply * f.simTimeInterval:.0f} s")

    def _in_force(self, tick, setup, live, still):
        """The allocation agreed takes force: every live lead plans its own route over its
        targets not yet reached (as far as it knows), on board, from where its reference is
        now; the sub-swarms whose routes change switch together at this tick."""
        _, routes, causes = self.pending
        self.pending = None
        f, mission = setup.formation, self.mission
        n, areas = self.n_targets, self.monitor.world.search_areas
        xy, value, demand = self.node_table()
        out = Replanned()
        cruise = {s: setup.timing.cruise[s] if setup.timing is not None else f.uavSpeed for s in live}
        radius = max((turn_radius(setup, s, cruise[s]) for s in live), default=0.0)
        for s in sorted(live):
            k = self.knowledge[s]
            mine = [t for t in routes.get(s, []) if t not in k.reached and (t < n or t - n not in k.searched)]
            self.decisions.append(dict(tick=tick, subswarm=s, route=list(mine), known=dict(k.known),
                                       threats=dict(k.threats), told=list(k.told)))
            lead = Fleet(s, reference_pose(setup, s, tick), mission.capacity - self._served(s),
                         mission.endurance_s - tick * f.simTimeInterval, cruise[s],
                         uavs=int(np.sum(still & (setup.layout.subswarm == s))))
            mine_out = replan([lead], mine, xy, demand, value, np.asarray(mission.depot, float),
                              self.paths_for(set(k.threats)), setup, self.cell_size, radius,
                              self.exposure_for(set(k.threats)) if self.exposure_for else None,
                              search=set(range(n, n + len(areas))), survival=self._survival(set(k.threats)))
            out.routes.update(mine_out.routes)
            out.flown.update(mine_out.flown)
            out.dropped.update(mine_out.dropped)
        before = self.dropped
        self.dropped = {t: why for t, why in out.dropped.items() if t < n}
        revealed = {h for s in live for h, source in self.knowledge[s].threats.items() if source != "takeoff"}
        changed = [s for s in sorted(live) if out.routes.get(s) is not None and
                   (out.routes[s] != self._ahead(s) or
                    crosses(route_ahead(setup, s, tick), [self.monitor.world.threats[h] for h in revealed]))]
        if not changed and self.gone <= self.told_gone and self.dropped == before:
            return None
        revision = revision_of(len(self.revisions) + 1, tick, "+".join(causes), out, changed, self.gone)
        for s in changed:
            self.nodes[s] = [t for t in self.nodes.get(s, []) if self.knowledge[s].reached.get(t) == s] + out.routes[s]
        self.told_gone = set(self.gone)
        self.revisions.append(dict(number=revision.number, tick=tick, cause=revision.cause, changed=changed,
                                   latency_s=0.0, dropped=dict(self.dropped)))
        self.history.append((tick, {s: list(t) for s, t in self.serving.items()}))
        self.gone_at[tick] = set(self.gone)
        if self.progress:
            self.progress(f"revision {revision.number} at {tick * f.simTimeInterval:.0f} s ({revision.cause}): "
                          f"sub-swarms {changed} switch, dropped {self.dropped or 'none'}")
        return revision

    def _ahead(self, s):
        """Sub-swarm s's nodes in force not yet reached or searched, as its lead knows."""
        k, n = self.knowledge[s], self.n_targets
        return [t for t in self.nodes.get(s, []) if t not in k.reached and (t < n or t - n not in k.searched)]

    def ahead(self, s):
        """The nodes sub-swarm s's revised route flies over from the revision's tick, in its
        waypoints' order (router.inflight.InFlight.ahead's): target ids, -1 for a search area's
        centre."""
        n = self.n_targets
        return [t if t < n else -1 for t in self.nodes.get(s, []) if self.knowledge[s].reached.get(t) != s]

    def _served(self, s):
        """Demand sub-swarm s has served (its lead knows its own)."""
        demand = self.mission.demand[1:]
        return sum(int(demand[t]) for t, by in self.knowledge[s].reached.items() if by == s)

    # --- the check ------------------------------------------------------------------------------
    def information_violations(self) -> list:
        """Every lead decision's targets and threats that its lead did not know by a valid
        way: known at take-off, perceived by its own sub-swarm (an event of the world's log
        for it, at or before the decision), or told in a message it took in that the channel
        delivered to it (its delivery log: exchange, sender, receiver, round)."""
        found = {(h.subswarm, h.target, h.tick) for h in self.monitor.log if h.kind == "target_found"}
        revealed = {(h.subswarm, h.threat, h.tick) for h in self.monitor.log if h.kind == "threat_revealed"}
        delivered = self.channel.deliveries
        out = []
        for d in self.decisions:
            s, tick = d["subswarm"], d["tick"]
            took_in = {(key, r, peer) for key, r, peer in d["told"] if (key, peer, s, r) in delivered}
            for t in d["route"]:
                if t < self.n_targets and not _valid(d["known"].get(t), (s, t), tick, found, took_in):   # areas: in the mission
                    out.append(dict(tick=tick, subswarm=s, target=t, source=d["known"].get(t)))
            for k, source in d["threats"].items():
                if not _valid(source, (s, k), tick, revealed, took_in):
                    out.append(dict(tick=tick, subswarm=s, threat=k, source=source))
        return out

    def summary(self) -> dict:
        """The auctions' figures and the checks, for the flight's record."""
        a = self.auctions
        return dict(auctions=len(a), rounds=[r["rounds"] for r in a],
                    converged=[r["converged"] for r in a], messages=[r["messages"] for r in a],
                    settled=[r["settled"] for r in a], auction_conflicts=sum(len(r["conflicts"]) for r in a),
                    information_violations=len(self.information_violations()),
                    gone_at={t: sorted(g) for t, g in self.gone_at.items()},
                    diameters=[r["diameter"] for r in a],
                    decisions=len(self.decisions), hops=self.channel.hops, hops_lost=self.channel.lost)


def _valid(source, what, tick, perceived, took_in) -> bool:
    """Whether a lead knew `what` ((sub-swarm, target or threat)) by a valid way at `tick`:
    at take-off; perceived (in the world's log `perceived`: (sub-swarm, item, tick)) no later;
    or told in a message it took in that the channel delivered (`took_in`)."""
    if source == "takeoff":
        return True
    if isinstance(source, tuple) and source[0] == "perceived":
        return source[1] <= tick and (*what, source[1]) in perceived
    if isinstance(source, tuple) and source[0] == "told":
        return (source[2], source[3], source[1]) in took_in
    return False

