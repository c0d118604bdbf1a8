"""What every in-flight decider shares, no ROS: the central re-planner (router.inflight.
InFlight, a perfect view) and the leads' consensus (router.consensus_flight.Consensus, each
lead from what it knows). Both take the same steps at a checkpoint, here in one place:

1. the world's events (router.monitor) and the UAVs to remove, counted by cause (losses);
2. what the decider knows, and whether it calls for a new allocation (its own);
3. the allocation (router.retask through router.replan, or CBBA among the leads);
4. each route planned over the node table (the targets, then the search areas of demand
   0: node_table) from the sub-swarm's reference at the switching tick (router.replan);
5. the revision (router.replan.revision_of), recorded in `history` and `revisions`.

Decision, the checkpoint's answer, is the same for both, so the batch engine and the nodes
take either alike."""
from dataclasses import dataclass, field

import numpy as np

LOSS_CAUSE = {"shot_down": "threat", "lost": "scripted", "host": "host"}
SEARCH_PRIZE = 1e-3       # a search area's value, times the least target's: trimmed for endurance before any target


@dataclass
class Decision:
    lost: list = field(default_factory=list)     # UAVs to remove at this tick
    revision: object = None                      # uav_agent.revision.Revision in force from this tick
    happened: list = field(default_factory=list)  # the monitor's events


class Decider:
    """mission (router.mission.Mission), monitor (router.monitor.Monitor: the world),
    serving: sub-swarm -> the target ids of the take-off plan."""

    def __init__(self, mission, monitor, serving):
        self.mission, self.monitor = mission, monitor
        # sub-swarm -> the nodes its route in force flies over, in order: target ids, and
        # len(targets) + a for search area a (the monitor's world holds the areas searched for)
        self.nodes = {s: list(t) for s, t in serving.items()}
        self.history = [(0, {s: list(t) for s, t in serving.items()})]   # (tick, serving) of each plan in force
        self.gone = set()            # sub-swarms with no UAV left flying
        self.dropped = {}            # target -> reason, of the latest re-plan
        self.revisions = []          # a record per revision
        self.lost_by = {}            # cause -> UAVs

    @property
    def n_targets(self) -> int:
        return len(self.mission.targets)

    @property
    def serving(self) -> dict:
        """sub-swarm -> the targets it serves in the plan in force (its nodes less the areas)."""
        n = self.n_targets
        return {s: [t for t in nodes if t < n] for s, nodes in self.nodes.items()}

    def losses(self, happened, flying, setup, declared=()):
        """(UAVs to remove, (n,) bool still flying after them, sub-swarms with one still
        flying) of the checkpoint's events; each loss counted by cause (declared: the UAVs
        the clock declared lost since the last checkpoint, its host gone)."""
        lost = []
        for h in happened:
            if h.kind in ("shot_down", "lost"):
                lost += [u for u in h.uavs if u not in lost]
                self._count(LOSS_CAUSE[h.kind], len(h.uavs))
        if len(declared):
            self._count("host", len(declared))
        still = flying.copy()
        still[lost] = False
        live = {s for s in self.nodes if np.any(still & (setup.layout.subswarm == s))}
        return lost, still, live

    def _count(self, cause, count):
        self.lost_by[cause] = self.lost_by.get(cause, 0) + count

    def _done_by(self, node):
        """The sub-swarm that reached this node (a target, or searched an area), or None: the world's record."""
        n = self.n_targets
        done = self.monitor.reached.get(node) if node < n else self.monitor.searched.get(node - n)
        return done[0] if done else None

    def _survival(self, known):
        """replan's survival odds along a reference under the threats `known`, when threats
        shoot (None otherwise)."""
        if not self.monitor.world.attrition:
            return None
        known = sorted(known)
        return lambda xy: self.monitor.survival_along(xy, known)

    def node_table(self):
        """(xy (k, 2), value (k,), demand (k,)) of the nodes routes are planned over: the
        targets, then the search areas (demand 0, a token value)."""
        mission, areas = self.mission, self.monitor.world.search_areas
        xy = np.vstack([np.asarray(mission.targets, float).reshape(-1, 2), areas[:, :2]])
        value = np.concatenate([mission.value, np.full(len(areas), SEARCH_PRIZE * mission.value.min())])
        demand = np.concatenate([mission.demand[1:], np.zeros(len(areas), dtype=np.asarray(mission.demand).dtype)])
        return xy, value, demand
