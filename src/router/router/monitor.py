"""The mission monitor's rules (no ROS): what happened in flight, judged at each checkpoint
tick (uav_agent.batch.checkpoint_steps) over the interval since the last one. Each rule
reads the plan's references (where each sub-swarm's formation is at every tick: plan
knowledge every agent has) and which UAVs still fly, never the schedule's windows, so the
batch engine and the graph, in either schedule, judge the same events at the same ticks.

- reached: a target is reached when the reference of a sub-swarm that serves it, with a UAV
  still flying, passes within the mission's target radius (the centre flies over it);
- target found: a hidden target is found when such a reference passes within
  `adaptive.sensor_range_m` of it;
- area searched: a search area (the mission's `search_areas`) is searched when such a
  reference passes within sensor_range_m - its radius of its centre (every point of it
  then within sensor range);
- threat revealed: a hidden threat reveals itself when a reference passes inside its detect
  radius over a cell it sees at the layers' clearance (the flight level the plan's risk is
  measured at, as router.flown measures a flown track);
- attrition (`adaptive.attrition`): each flying UAV, at its slot, inside a threat's kill
  radius over a cell the threat sees at the clearance (plus its layer's offset) is shot down with probability
  1 - (1 - lethality) ** (exposure / LETHALITY_EXPOSURE_S), drawn from a generator seeded
  by (mission seed, tick, UAV);
- scripted losses (`events:`) at the first checkpoint at or after their time or after their
  target was reached.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from uav_agent import model as m

LETHALITY_EXPOSURE_S = 60.0   # a threat's lethality: the kill probability of this long inside its kill zone, seen


def survival_odds(lethality, exposed_s):
    """The chance a UAV survives `exposed_s` seconds inside a threat's kill zone, seen by it."""
    return (1.0 - lethality) ** (np.asarray(exposed_s, dtype=float) / LETHALITY_EXPOSURE_S)


@dataclass
class World:
    """The mission's truth, as the monitor knows it."""
    targets_xy: np.ndarray         # (n, 2)
    hidden_targets: np.ndarray     # (n,) bool
    target_radius_m: float
    sensor_range_m: float
    threats: list                  # terrain_server Threat, every threat (hidden ones too)
    hidden_threats: np.ndarray     # (k,) bool
    threat_masked_agl: np.ndarray  # (k, rows, cols): lowest AGL each threat sees over a cell
    grid: object                   # terrain_server.grid.Grid
    altitude_agl: float            # the clearance the layers are computed at (the plan's flight level), m
    attrition: bool = False
    seed: int = 1
    events: list = field(default_factory=list)   # router.mission.Event
    search_areas: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))   # (k, 3) x, y, radius_m


@dataclass
class Happened:
    tick: int
    kind: str                      # reached, target_found, area_searched, threat_revealed, shot_down, lost
    subswarm: int = -1
    target: int = -1
    threat: int = -1
    uavs: tuple = ()
    area: int = -1


class Monitor:
    def __init__(self, world: World, period: int, dt: float):
        self.world = world
        self.period = period
        self.dt = dt
        self.known_targets = set(np.flatnonzero(~world.hidden_targets).tolist())
        self.known_threats = set(np.flatnonzero(~world.hidden_threats).tolist())
        self.reached = {}              # target -> (sub-swarm, tick)
        self.searched = {}             # search area -> (sub-swarm, tick)
        self.fired = set()             # scripted events already fired (index)
        self.log = []                  # every Happened, in order

    def check(self, tick, setup, flying, serving) -> list:
        """What happened in (tick - period, tick]; flying: (n,) bool UAVs still flying;
        serving: sub-swarm -> the targets it serves in the plan in force."""
        w = self.world
        happened = []
        ticks = np.arange(max(tick - self.period + 1, 0), tick + 1)
        alive = {s for s in range(len(setup.route_len)) if np.any(flying & (setup.layout.subswarm == s))}
        tracks = {s: _reference_xy(setup, s, ticks) for s in alive}
        for s in sorted(alive):
            xy = tracks[s]
            for t in serving.get(s, []):
                if t not in self.reached and _nearest(xy, w.targets_xy[t]) <= w.target_radius_m:
                    self.reached[t] = (s, tick)
                    happened.append(Happened(tick, "reached", s, target=t))
            for t in sorted(set(range(len(w.targets_xy))) - self.known_targets):
                if _nearest(xy, w.targets_xy[t]) <= w.sensor_range_m:
                    self.known_targets.add(t)
                    happened.append(Happened(tick, "target_found", s, target=t))
            for a, (x, y, radius) in enumerate(w.search_areas):
                if a not in self.searched and _nearest(xy, (x, y)) <= w.sensor_range_m - radius:
                    self.searched[a] = (s, tick)
                    happened.append(Happened(tick, "area_searched", s, area=a))
            for k in sorted(set(range(len(w.threats))) - self.known_threats):
                if self._sees(k, xy, w.altitude_agl, w.threats[k].detect_radius).any():
                    self.known_threats.add(k)
                    happened.append(Happened(tick, "threat_revealed", s, threat=k))
        if w.attrition:
            happened += self._attrition(tick, setup, flying, ticks)
        happened += self._scripted(tick, setup, flying)
        self.log += happened
        return happened

    def _sees(self, k, xy, agl, radius):
        w = self.world
        return sees(w.threats[k], w.threat_masked_agl[k], w.grid, xy, agl, radius)

    def survival_along(self, xy, threats):
        """(len(xy),): the chance a UAV flying the ticks of `xy` (the formation's centre at
        the plan's flight level) survives the attrition of `threats` (indices) up to each
        tick: the attrition rule's odds, for the re-planner's expected value."""
        w = self.world
        out = np.ones(len(xy))
        for k in threats:
            seen = self._sees(k, xy, w.altitude_agl, w.threats[k].kill_radius)
            out *= survival_odds(w.threats[k].lethality, np.cumsum(seen) * self.dt)
        return out

    def _attrition(self, tick, setup, flying, ticks):
        w = self.world
        out = []
        downed = {}
        for uav in np.flatnonzero(flying):
            s = int(setup.layout.subswarm[uav])
            plan = setup.states[uav]
            xy = _reference_xy(setup, s, ticks, plan[m.FORE], plan[m.LANE])
            survive = 1.0
            for k, threat in enumerate(w.threats):
                exposed = self._sees(k, xy, w.altitude_agl + plan[m.LAYER_Z], threat.kill_radius).sum() * self.dt
                if exposed:
                    survive *= survival_odds(threat.lethality, exposed)
            if survive < 1.0 and np.random.default_rng([w.seed, tick, int(uav)]).random() < 1.0 - survive:
                downed.setdefault(s, []).append(int(uav))
        for s, uavs in sorted(downed.items()):
            out.append(Happened(tick, "shot_down", s, uavs=tuple(uavs)))
        return out

    def _scripted(self, tick, setup, flying):
        out = []
        for i, e in enumerate(self.world.events):
            if i in self.fired:
                continue
            due = (tick * self.dt >= e.at_s) if not math.isnan(e.at_s) else e.after_target in self.reached
            if not due:
                continue
            self.fired.add(i)
            if e.kind == "lose_subswarm":
                uavs = np.flatnonzero(flying & (setup.layout.subswarm == e.subswarm)).tolist()
                out.append(Happened(tick, "lost", e.subswarm, uavs=tuple(uavs)))
            else:
                for s in sorted({int(setup.layout.subswarm[u]) for u in e.uavs if flying[u]}):
                    uavs = [u for u in e.uavs if flying[u] and setup.layout.subswarm[u] == s]
                    out.append(Happened(tick, "lost", s, uavs=tuple(uavs)))
        return out


def _reference_xy(setup, s, ticks, fore=0.0, lane=0.0):
    """(len(ticks), 2): where sub-swarm s's reference (or its slot (fore, lane)) is at each tick."""
    ref = setup.refs[s, : setup.ref_len[s]]
    out = np.empty((len(ticks), 2))
    for i, t in enumerate(ticks):
        out[i, 0], out[i, 1], _ = m.slot_position(ref, int(t), fore, lane)
    return out


def _nearest(xy, point):
    return float(np.hypot(xy[:, 0] - point[0], xy[:, 1] - point[1]).min()) if len(xy) else math.inf


def sees(threat, masked_agl, grid, xy, agl, radius):
    """(len(xy),) bool: the threat (its masked_agl, rows x cols) sees a vehicle `agl` m above
    the ground at each point xy (k, 2) within `radius` of it."""
    inside = np.hypot(xy[:, 0] - threat.x, xy[:, 1] - threat.y) <= radius
    inside &= grid.contains(xy[:, 0], xy[:, 1])
    out = np.zeros(len(xy), dtype=bool)
    if inside.any():
        rows, cols = grid.cell_of(xy[inside, 0], xy[inside, 1])
        out[inside] = masked_agl[rows, cols] <= agl
    return out
