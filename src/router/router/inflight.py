"""The router in flight (no ROS): at each checkpoint, the monitor's events (router.monitor)
turned into the UAVs to remove and, when the mission needs it, a plan revision re-planned
from the sub-swarms still flying (router.replan). One rule for the batch engine
(swarm_bringup.adaptive) and the router node, so that both decide the same at the same tick.

Re-planning is triggered by a sub-swarm gone (no UAV of it left flying: lost, shot down, its
host killed), a target of opportunity found, or a pop-up threat revealed (the routes that
would cross its detect ring are re-planned even when their targets stay).

Search areas (the mission's `search_areas`: where targets of opportunity are expected) are
flown over with what the targets leave: at the first checkpoint (cause `search`) and at every
later re-plan, each area not yet searched is an open node of demand 0 (router.replan's
`search`): the targets are assigned and ordered as without the areas, and each area is then
inserted where it adds the fewest metres with the endurance the targets leave (no target is
dropped for a search: endurance trims an area first). No search risks UAVs: an area whose
centre lies within a known threat's kill radius and the formation's avoid margin is left out,
and no straight leg over a known kill zone leads to or from an area. Its centre is a fly-over
waypoint of no target."""
import time

import numpy as np

from path_planner.problem import PlannedSurfaces, Surface
from uav_agent import model as m
from uav_agent.reference import centred_slots, turn_radius_m
from uav_agent.revision import reference_pose
from uav_agent.swarm import build_swarm, subswarm_body

from .decider import Decider, Decision
from .replan import Fleet, replan, revision_of
from .retask import DROP_UNREACHABLE, exposure_matrix

REPLAN_ON = ("target_found", "threat_revealed")     # and a sub-swarm gone


class InFlight(Decider):
    """paths_for(known threat indices) -> the `paths` function of router.replan for the
    layers with those threats known (the planner core in process, or the pool);
    exposure_for(known threat indices), if given, -> replan's `exposure`."""

    def __init__(self, mission, monitor, serving, paths_for, cell_size, replanning=True, progress=None,
                 exposure_for=None, avoid_margin_m=0.0):
        super().__init__(mission, monitor, serving)
        self.search_planned = False
        self.areas_unreachable = set()
        self.paths_for = paths_for
        self.exposure_for = exposure_for      # known threats -> replan's exposure(points), or None
        self.cell_size = cell_size
        self.avoid_margin_m = avoid_margin_m  # beyond a kill radius the formation keeps clear (avoid_margin)
        self.replanning = replanning
        self.progress = progress

    def decide(self, tick, flying, setup, declared=()) -> Decision:
        """flying: (n,) bool, the UAVs flying at `tick`; declared: UAVs the clock declared lost
        since the last checkpoint (a host killed), already out of `flying`."""
        mission, monitor = self.mission, self.monitor
        happened = monitor.check(tick, setup, flying, self.serving)
        lost, still, live = self.losses(happened, flying, setup, declared)
        gone = set(self.serving) - self.gone - live
        self.gone |= gone
        for s in gone:
            self.nodes[s] = [t for t in self.nodes[s] if self._done_by(t) == s]
        causes = {h.kind for h in happened if h.kind in REPLAN_ON} | ({"subswarm_gone"} if gone else set())
        if self.replanning and not self.search_planned and self._open_areas():
            causes.add("search")
        self.search_planned = True
        causes = sorted(causes)
        if not self.replanning or not causes:
            return Decision(lost, None, happened)
        started = time.perf_counter()
        f = setup.formation
        demand = mission.demand[1:]
        fleet = []
        for s in sorted(self.serving):
            if s in self.gone:
                continue
            served = sum(int(demand[t]) for t, (by, _) in monitor.reached.items() if by == s)
            cruise = setup.timing.cruise[s] if setup.timing is not None else f.uavSpeed
            fleet.append(Fleet(s, reference_pose(setup, s, tick), mission.capacity - served,
                               mission.endurance_s - tick * f.simTimeInterval, cruise,
                               uavs=int(np.sum(still & (setup.layout.subswarm == s)))))
        never = {t for t, why in self.dropped.items() if why == DROP_UNREACHABLE}
        open_targets = sorted(monitor.known_targets - set(monitor.reached) - never)
        n, areas = self.n_targets, monitor.world.search_areas
        nodes_xy, node_value, node_demand = self.node_table()
        radius = max((turn_radius(setup, fl.subswarm, fl.cruise) for fl in fleet), default=0.0)
        out = replan(fleet, open_targets + [n + a for a in self._open_areas()], nodes_xy, node_demand, node_value,
                     np.asarray(mission.depot, float), self.paths_for(monitor.known_threats), setup, self.cell_size,
                     radius, self.exposure_for(monitor.known_threats) if self.exposure_for else None,
                     search=set(range(n, n + len(areas))), survival=self._survival(monitor.known_threats))
        self.areas_unreachable |= {t - n for t, why in out.dropped.items() if t >= n and why == DROP_UNREACHABLE}
        before, self.dropped = self.dropped, {t: why for t, why in out.dropped.items() if t < n}
        revealed = [monitor.world.threats[h.threat] for h in happened if h.kind == "threat_revealed"]
        changed = [fl.subswarm for fl in fleet if out.routes.get(fl.subswarm) != self._remaining(fl.subswarm)
                   or crosses(route_ahead(setup, fl.subswarm, tick), revealed)]
        if not changed and not gone and self.dropped == before:
            return Decision(lost, None, happened)
        # a revision with no route changed still says what is gone and dropped (the record's)
        for s in changed:
            done = [t for t in self.nodes.get(s, []) if self._done_by(t) == s]
            self.nodes[s] = done + out.routes[s]
        number = len(self.revisions) + 1
        revision = revision_of(number, tick, "+".join(causes), out, changed, self.gone)
        self.revisions.append(dict(number=number, tick=tick, cause=revision.cause, changed=changed,
                                   latency_s=round(time.perf_counter() - started, 3),
                                   dropped={int(t): r for t, r in out.dropped.items()}))
        self.history.append((tick, {s: list(t) for s, t in self.serving.items()}))
        if self.progress:
            self.progress(f"revision {number} at {tick * f.simTimeInterval:.0f} s ({revision.cause}): sub-swarms "
                          f"{changed} re-planned, dropped {self.dropped or 'none'}")
        return Decision(lost, revision, happened)

    def _remaining(self, s):
        return [t for t in self.nodes.get(s, []) if self._done_by(t) is None]

    def _open_areas(self):
        """The search areas neither searched yet nor found unreachable, nor where a known
        threat can kill (a centre within its kill radius and the avoid margin: a search
        must not cost UAVs)."""
        w = self.monitor.world
        centres = w.search_areas[:, :2]
        safe = np.ones(len(centres), dtype=bool)
        for k in self.monitor.known_threats:
            safe &= ~in_kill_reach(w.threats[k], centres, self.avoid_margin_m)
        return [a for a in np.flatnonzero(safe).tolist()
                if a not in self.monitor.searched and a not in self.areas_unreachable]

    def ahead(self, s):
        """The nodes sub-swarm s's revised route flies over from the revision's tick, in its
        waypoints' order: target ids, and -1 for the centre of a search area."""
        n = len(self.mission.targets)
        return [t if t < n else -1 for t in self.nodes.get(s, []) if self._done_by(t) != s]


def route_ahead(setup, s, tick):
    """(k, 2): the waypoints of sub-swarm s's route still ahead of its reference at `tick`."""
    ref = setup.refs[s, : setup.ref_len[s]]
    k = int(ref[min(tick, len(ref) - 1), m.R_WAYPOINT])
    return setup.routes[s, max(k - 1, 0): setup.route_len[s], :2]


def crosses(route_xy, threats):
    """Whether a route passes inside the detect ring of one of `threats`."""
    return any(np.any(np.hypot(route_xy[:, 0] - t.x, route_xy[:, 1] - t.y) <= t.detect_radius) for t in threats)


def half_width(setup, s):
    """Farthest slot of sub-swarm s from its centre, m (horizontal)."""
    fore, lane, _ = centred_slots(subswarm_body(setup.layout, s))
    return float(np.hypot(fore, lane).max())


def turn_radius(setup, s, cruise):
    """The turn radius of sub-swarm s's rigid formation at airspeed `cruise` (reference.turn_radius_m)."""
    return turn_radius_m(setup.formation, subswarm_body(setup.layout, s), cruise)


def mission_layout(formation, subswarm_uavs, depot):
    """A SwarmSetup of every sub-swarm of the mission laid out at the depot (slots only;
    the routes are placeholders): what each sub-swarm's formation looks like."""
    route = [tuple(depot), (depot[0] + 1000.0, depot[1])]
    return build_swarm(formation, [route] * len(subswarm_uavs), None, list(subswarm_uavs))


def in_kill_reach(threat, xy, margin_m):
    """(len(xy),) bool: points (k, 2) within the threat's kill radius plus margin_m (the
    formation's avoid margin: a sub-swarm over such a point has a slot in the kill ring)."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    return np.hypot(xy[:, 0] - threat.x, xy[:, 1] - threat.y) <= threat.kill_radius + margin_m


def avoid_margin(layout_setup, cell_size):
    """How far beyond a revealed threat's kill radius its ring is avoided: the widest
    formation's half-width (its outer slots must stay out too) and a cell."""
    return max(half_width(layout_setup, s) for s in range(len(layout_setup.route_len))) + cell_size


class KnownSurfaces:
    """The planner's surface for each set of known threats at the mission's avoid margin
    (path_planner PlannedSurfaces over the layers of every threat, hidden ones too), and the
    exposure function of router.replan on it. The batch engine and the router node in flight
    use the same."""

    key = staticmethod(PlannedSurfaces.key)

    def __init__(self, layers, margin_m):
        self.planned, self.margin_m = PlannedSurfaces(layers), margin_m

    def revealed(self, known) -> tuple:
        return self.planned.revealed(known)

    def __call__(self, known) -> Surface:
        return self.planned(known, self.margin_m)

    def exposure(self, known):
        surface = self(known)
        return lambda points: exposure_matrix(points, surface.kill, surface.cell_size,
                                              (surface.origin_x, surface.origin_y))
