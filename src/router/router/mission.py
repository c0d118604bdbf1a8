"""Mission files (config/missions/*.yaml): depot, targets and demands, capacity,
sub-swarm sizes, planner weights, router settings. Errors name the file and the field."""
import math
from dataclasses import MISSING, dataclass, field, fields, replace

import numpy as np
import yaml

from path_planner.problem import PlanningError, Weights
from sim_clock.protocol import Simulation
from terrain_server.geo import POSITION_KEYS, GeoError, MapFrame, position_of
from uav_agent.channel import Comms
from uav_agent.targets import TARGET_RADIUS_M

from .mission_geojson import SOURCE_KEY, GeoJsonMissionError, mission_from_geojson


class MissionError(ValueError):
    pass


@dataclass
class Mission:
    name: str
    depot: tuple
    targets: np.ndarray          # (n, 2) map metres
    demand: np.ndarray           # (n + 1,), demand[0] = 0 (the depot)
    capacity: int
    subswarm_uavs: list
    weights: Weights             # the mission's, the rest Weights' defaults
    router: "RouterSettings" = None  # the mission's router: section (defaults: RouterSettings')
    target_radius_m: float = TARGET_RADIUS_M   # reached when a UAV of its sub-swarm passes this near (targets.py)
    tot_targets: tuple = ()          # time on target (thesis 7.2): these targets' sub-swarms are timed
    tot_time_s: float = math.nan     # their first UAVs arrive at this sim time (nan: all together)
    value: np.ndarray = None         # (n,) what serving each target is worth (default 1)
    hidden: np.ndarray = None        # (n,) bool: a target of opportunity, unknown until a UAV senses it
    endurance_s: float = math.inf    # vehicles.endurance_s: flight time a UAV has, s
    threats: list = field(default_factory=list)   # mission threats (dicts, parsed against the grid later)
    hidden_threats: tuple = ()       # their names that are hidden (pop-up threats)
    adaptive: "Adaptive" = None
    events: list = field(default_factory=list)    # scripted Event entries
    search_areas: np.ndarray = None  # (k, 3) x, y, radius_m: where targets of opportunity are expected
    simulation: Simulation = Simulation()         # the simulation: section (schedule, duration)
    formation: dict = field(default_factory=dict)  # simulation.formation: formation parameters it overrides
    has_adaptive_section: bool = False            # the file has an adaptive: section (even an empty one)
    comms: Comms = Comms()                        # the comms: section: the leads' radio links

    def __post_init__(self):
        n = len(self.targets)
        self.value = np.ones(n) if self.value is None else np.asarray(self.value, dtype=float)
        self.hidden = np.zeros(n, dtype=bool) if self.hidden is None else np.asarray(self.hidden, dtype=bool)
        if self.adaptive is None:
            self.adaptive = Adaptive()
        self.search_areas = np.zeros((0, 3)) if self.search_areas is None else \
            np.asarray(self.search_areas, dtype=float).reshape(-1, 3)
        if self.router is None:
            self.router = RouterSettings()

    @property
    def duration_s(self) -> float:
        """simulation.duration_s: simulated seconds at most."""
        return self.simulation.duration_s

    @property
    def fleet(self) -> dict:
        """The Gvr's fleet constraints of this mission: one route per sub-swarm at most, the
        timed targets on different routes (Gvr customer ids are target ids + 1)."""
        return dict(max_routes=len(self.subswarm_uavs), apart=[t + 1 for t in self.tot_targets])

    def in_flight_features(self) -> list:
        """What of this mission only an adaptive flight serves (hidden targets, pop-up threats,
        scripted events, attrition); empty for a mission planned once at take-off (its known
        threats are the terrain's, known at take-off)."""
        out = []
        if self.hidden.any():
            out.append("hidden targets")
        if self.hidden_threats:
            out.append("pop-up threats")
        if self.events:
            out.append("events")
        if self.adaptive.attrition:
            out.append("adaptive.attrition")
        if len(self.search_areas):
            out.append("search_areas")
        return out

    def take_off(self):
        """(the mission of the targets known at take-off, their ids in this mission): the
        router plans the take-off plan on it; ids maps its target t back to ids[t]."""
        ids = np.flatnonzero(~self.hidden)
        if len(ids) == len(self.targets):
            return self, ids
        if any(t not in ids for t in self.tot_targets):
            raise MissionError(f"mission {self.name}: time_on_target: a timed target is hidden")
        keep = {int(t): k for k, t in enumerate(ids)}
        return replace(self, targets=self.targets[ids], demand=np.concatenate([[0], self.demand[1:][ids]]),
                       value=self.value[ids], hidden=self.hidden[ids], events=[], search_areas=None,
                       tot_targets=tuple(keep[t] for t in self.tot_targets)), ids

    @property
    def points(self):
        """(n + 1, 2): the depot, then the targets; index = node id."""
        return np.vstack([np.asarray(self.depot, float)[None, :], self.targets])


@dataclass(frozen=True)
class Adaptive:
    """The mission's `adaptive:` section: what the swarm senses and does in flight."""
    replan: bool = True              # re-task on events (false: the take-off plan is frozen)
    attrition: bool = False          # threats shoot down the UAVs they see inside their kill radius
    sensor_range_m: float = 2000.0   # a hidden target is found when a sub-swarm passes this near
    seed: int = 1                    # the attrition draws
    allocation: str = "central"      # who re-tasks in flight: one of ALLOCATIONS


ALLOCATIONS = ("central", "consensus")   # the router with a perfect view; the leads over the comms: links
EVENT_KINDS = {"lose_subswarm": "subswarm", "lose_uavs": "uavs"}


@dataclass(frozen=True)
class Event:
    """A scripted event of the mission's `events:` list: at sim time `at_s`, or at the first
    checkpoint after target `after_target` was reached."""
    kind: str                        # one of EVENT_KINDS
    at_s: float = math.nan
    after_target: int = -1
    subswarm: int = -1
    uavs: tuple = ()


@dataclass(frozen=True)
class RouterSettings:
    """The mission's `router:` section, the one home of its defaults and least values, for the
    router node (whose parameters may override population, generations and seed) and
    router.offline alike."""
    population: int = 12             # GA population
    generations: int = 15            # GA generations
    seed: int = 1                    # the GA's seed, and the triplets' goal seeds
    turn_moves: int = 3              # turn-search candidates bought per child (0: none)
    triplets: str = "formation"      # what a triplet costs: as the sub-swarm's formation flies it, or one vehicle
    # the take-off plan: the least cost (the GVR's own), or the candidate plan (risk weights
    # scaled, swarm_bringup.choice) with the best expected value served, or the best quantile of it
    choose: str = "cost"
    choose_draws: int = 20           # draws of the mission's stochastic parts per candidate plan
    choose_quantile: float = 0.1     # with choose: quantile, the quantile of value served compared

    LEAST = {"population": 2, "generations": 0, "seed": 0, "turn_moves": 0, "choose_draws": 1}
    CHOICES = {"triplets": ("formation", "single_vehicle"), "choose": ("cost", "expected_value", "quantile")}
    FRACTIONS = ("choose_quantile",)

    def problem(self, key, value):
        """What is wrong with `value` for field `key`, or None."""
        if key in self.CHOICES:
            return None if value in self.CHOICES[key] else f"expected one of {', '.join(self.CHOICES[key])}, got {value!r}"
        if key in self.FRACTIONS:
            ok = not isinstance(value, bool) and isinstance(value, (int, float)) and 0.0 < value < 1.0
            return None if ok else f"expected a number in (0, 1), got {value!r}"
        if key not in self.LEAST:
            return f"unknown setting (known: {', '.join([*self.LEAST, *self.CHOICES, *self.FRACTIONS])})"
        if isinstance(value, bool) or not isinstance(value, int) or not self.LEAST[key] <= value <= 10**9:
            return f"expected an integer >= {self.LEAST[key]}, got {value!r}"
        return None

    def overridden(self, values: dict) -> "RouterSettings":
        """These settings with `values` (a node's router.* parameters) in place; ValueError naming the field."""
        for key, value in values.items():
            why = self.problem(key, value)
            if why:
                raise ValueError(f"router.{key}: {why}")
        return replace(self, **values)


def _num(value, where):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise MissionError(f"{where}: expected a finite number, got {value!r}")
    return float(value)


def load_mission_doc(path) -> dict:
    """The mission file as a mapping: YAML, or a GeoJSON FeatureCollection (mission_geojson)."""
    try:
        with open(path) as handle:
            doc = yaml.safe_load(handle)
    except OSError as exc:
        raise MissionError(f"mission {path}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise MissionError(f"mission {path}: not valid YAML or JSON ({exc})") from None
    if isinstance(doc, dict) and (doc.get("type") == "FeatureCollection" or str(path).endswith((".geojson", ".json"))):
        try:
            doc = mission_from_geojson(doc, f"mission {path}")
        except GeoJsonMissionError as exc:
            raise MissionError(str(exc)) from None
    if not isinstance(doc, dict):
        raise MissionError(f"mission {path}: expected a mapping at the top level")
    return doc


def check_mission(path) -> None:
    """Everything of a mission file that needs no terrain (a process's early refusal, before
    it has the planning grid); MissionError naming the field."""
    load_mission(path, unplaced=True)


REQUIRED = ("name", "depot", "targets", "vehicles", "subswarm_uavs")
TARGET_DEFAULTS = {"demand": 1, "value": 1.0, "hidden": False}     # a target's optional fields
SECTIONS = (*REQUIRED, "target_radius_m", "weights", "router", "simulation", "time_on_target", "threats",
            "adaptive", "events", "search_areas", "comms")


@dataclass(frozen=True)
class Vehicles:
    """The mission's `vehicles:` section."""
    capacity: int                    # targets' demand a sub-swarm can serve
    endurance_s: float = math.inf    # flight time a UAV has, s


class _Reader:
    """One mission file read section by section: each parser takes its section, checks it and
    names the field at fault (`where`: the file); positions are placed on `grid`."""

    def __init__(self, path, grid, unplaced, doc=None):
        self.doc = load_mission_doc(path) if doc is None else doc
        self.where = f"mission {path}"
        self.grid, self.unplaced = grid, unplaced
        self.frame = MapFrame.of(grid) if grid is not None else None

    def fail(self, text):
        raise MissionError(f"{self.where}: {text}")

    def position(self, entry, label):
        try:
            if self.grid is None and ("lat" in entry or "lon" in entry) and not self.unplaced:
                raise GeoError(f"{label}: lat/lon given, but the mission is read without its terrain "
                               "(pass the planning grid) to place it")
            return position_of(entry, label, self.frame, self.grid, place=not self.unplaced)
        except GeoError as exc:
            raise MissionError(f"{self.where}: {exc}") from None

    def top_level(self):
        for key in REQUIRED:
            if key not in self.doc:
                self.fail(f"missing '{key}'")
        unknown = sorted(set(self.doc) - set(SECTIONS))
        if unknown:
            self.fail(f"{unknown[0]}: unknown section (known: {', '.join(SECTIONS)})")
        name = self.doc["name"]
        if not isinstance(name, str) or not name:
            self.fail(f"name: expected a non-empty string, got {name!r}")
        return name

    def depot(self):
        depot = self.doc["depot"]
        if not isinstance(depot, dict):
            self.fail("depot: expected {x: .., y: ..} or {lat: .., lon: ..}")
        return self.position(depot, depot.get(SOURCE_KEY, "depot"))

    def targets(self):
        """(xy, demand with the depot's 0 first, values, hidden) of the `targets:` list."""
        targets = self.doc["targets"]
        if not isinstance(targets, list) or not targets:
            self.fail("targets: expected a non-empty list")
        xy, demand, values, hidden = [], [0], [], []
        for i, t in enumerate(targets):
            if not isinstance(t, dict):
                self.fail(f"targets[{i}]: expected a mapping")
            t = dict(t)
            xy.append(self.position(t, t.pop(SOURCE_KEY, f"targets[{i}]")))
            d = t.get("demand", TARGET_DEFAULTS["demand"])
            if isinstance(d, bool) or not isinstance(d, int) or d < 1:
                self.fail(f"targets[{i}].demand: expected an integer >= 1, got {d!r}")
            demand.append(d)
            v = t.get("value", TARGET_DEFAULTS["value"])
            values.append(_num(v, f"{self.where}: targets[{i}].value"))
            if values[-1] <= 0:
                self.fail(f"targets[{i}].value: must be > 0, got {v!r}")
            h = t.get("hidden", TARGET_DEFAULTS["hidden"])
            if not isinstance(h, bool):
                self.fail(f"targets[{i}].hidden: expected true or false, got {h!r}")
            hidden.append(h)
            unknown = set(t) - set(POSITION_KEYS) - {"demand", "value", "hidden"}
            if unknown:
                self.fail(f"targets[{i}].{sorted(unknown)[0]}: unknown field (known: x, y or lat, lon; demand, value, hidden)")
        if not any(not h for h in hidden):
            self.fail("targets: every target is hidden; the take-off plan needs one it knows")
        return xy, demand, values, hidden

    def vehicles(self):
        section = self.doc["vehicles"]
        if not isinstance(section, dict):
            self.fail("vehicles: expected a mapping of capacity (and endurance_s)")
        unknown = sorted(set(section) - {"capacity", "endurance_s"})
        if unknown:
            self.fail(f"vehicles.{unknown[0]}: unknown field (known: capacity, endurance_s)")
        capacity = section.get("capacity")
        if isinstance(capacity, bool) or not isinstance(capacity, int) or capacity < 1:
            self.fail(f"vehicles.capacity: expected an integer >= 1, got {capacity!r}")
        endurance = section.get("endurance_s", Vehicles.endurance_s)
        if endurance != math.inf:
            endurance = _num(endurance, f"{self.where}: vehicles.endurance_s")
            if endurance <= 0:
                self.fail(f"vehicles.endurance_s: expected seconds > 0, got {endurance!r}")
        return Vehicles(capacity, float(endurance))

    def subswarm_uavs(self):
        uavs = self.doc["subswarm_uavs"]
        if not isinstance(uavs, list) or not uavs or any(isinstance(u, bool) or not isinstance(u, int) or u < 1
                                                         for u in uavs):
            self.fail(f"subswarm_uavs: expected a list of integers >= 1, got {uavs!r}")
        return uavs

    def target_radius(self):
        radius = self.doc.get("target_radius_m", TARGET_RADIUS_M)
        if isinstance(radius, bool) or not isinstance(radius, (int, float)) or not 0 < radius < 1e5:
            self.fail(f"target_radius_m: expected metres > 0, got {radius!r}")
        return float(radius)

    def router(self):
        section = self.doc.get("router") or {}
        if not isinstance(section, dict):
            known = [*RouterSettings.LEAST, *RouterSettings.CHOICES, *RouterSettings.FRACTIONS]
            self.fail(f"router: expected a mapping of {', '.join(known)}")
        try:
            return RouterSettings().overridden(section)
        except ValueError as exc:
            raise MissionError(f"{self.where}: {exc}") from None

    def simulation(self):
        """(Simulation, the formation parameters it overrides) of the `simulation:` section."""
        section = self.doc.get("simulation") or {}
        keys = [f.name for f in fields(Simulation)] + ["formation"]
        if not isinstance(section, dict) or set(section) - set(keys):
            self.fail(f"simulation: expected a mapping with keys {keys}, got {section!r}")
        values = {k: section[k] for k in keys[:-1] if k in section}
        if isinstance(values.get("duration_s"), int) and not isinstance(values["duration_s"], bool):
            values["duration_s"] = float(values["duration_s"])
        simulation = Simulation(**values)
        for key, what in simulation.problems():
            self.fail(f"simulation.{key}: {what}")
        formation = section.get("formation") or {}
        if not isinstance(formation, dict):
            self.fail("simulation.formation: expected a mapping of formation parameters")
        from uav_agent.formation import SwarmInputError, formation_from_dict
        try:
            formation_from_dict(formation, where="values")
        except SwarmInputError as exc:
            self.fail(f"simulation.formation: {exc}")
        return simulation, dict(formation)

    def list_of(self, name):
        section = self.doc.get(name)
        if section is None:
            return []
        if not isinstance(section, list):
            self.fail(f"{name}: expected a list")
        return section


def mission_defaults() -> dict:
    """Every optional field of a mission file and its default (dotted: `router.population`),
    from the sections' dataclasses, their one home."""
    out = {"target_radius_m": TARGET_RADIUS_M, **{f"targets[].{k}": v for k, v in TARGET_DEFAULTS.items()}}
    for section, cls in (("vehicles", Vehicles), ("router", RouterSettings), ("simulation", Simulation),
                         ("adaptive", Adaptive), ("weights", Weights), ("comms", Comms)):
        out.update({f"{section}.{f.name}": f.default for f in fields(cls) if f.default is not MISSING})
    return out


def load_mission(path, grid=None, unplaced=False, doc=None) -> Mission:
    """The mission of a file, every section checked. grid: the terrain's planning Grid
    (terrain_server.grid), which places lat/lon positions (on a georeferenced terrain) and
    refuses positions off the map; without it, positions must be map x/y metres and are not
    checked against a map (unplaced: lat/lon positions are checked as degrees and left NaN,
    for check_mission). doc: the file's mapping already read (and changed: a study's draw),
    `path` then only names it in errors."""
    r = _Reader(path, grid, unplaced, doc)
    name = r.top_level()
    depot = r.depot()
    xy, demand, values, hidden = r.targets()
    vehicles = r.vehicles()
    uavs = r.subswarm_uavs()
    if max(demand) > vehicles.capacity:
        r.fail(f"a target's demand {max(demand)} exceeds vehicles.capacity {vehicles.capacity}")
    known = sum(d for d, h in zip(demand[1:], hidden) if not h)
    if known > vehicles.capacity * len(uavs):
        r.fail(f"the targets' demand {known} exceeds what {len(uavs)} sub-swarms (subswarm_uavs) x "
               f"vehicles.capacity {vehicles.capacity} can serve ({vehicles.capacity * len(uavs)})")
    simulation, formation = r.simulation()
    tot_targets, tot_time = _time_on_target(r.doc.get("time_on_target"), len(xy), len(uavs), r.where)
    threats, hidden_threats = _threats(r.doc.get("threats"), r.where)
    adaptive = _adaptive(r.doc.get("adaptive"), r.where)
    events = [_event(e, i, len(xy), uavs, simulation.duration_s, r.where) for i, e in enumerate(r.list_of("events"))]
    areas = _search_areas(r.doc.get("search_areas"), adaptive.sensor_range_m, r.position, r.where)
    if adaptive.allocation == "consensus" and len(uavs) < 2:
        r.fail(f"adaptive.allocation: consensus needs at least 2 sub-swarms to agree, subswarm_uavs has {len(uavs)}")
    comms = _comms(r.doc.get("comms"), adaptive.seed, r.where)
    return Mission(name, depot, np.array(xy), np.array(demand, np.int64), vehicles.capacity, uavs,
                   _weights(r.doc.get("weights"), r.where), r.router(), r.target_radius(), tot_targets, tot_time,
                   np.array(values), np.array(hidden, dtype=bool), vehicles.endurance_s, threats, hidden_threats,
                   adaptive, events, areas, simulation, formation, "adaptive" in r.doc, comms)


def mission_threats(mission: Mission, grid, terrain_threats) -> list:
    """The mission's own threats (terrain_server Threats) placed on the grid, none named like
    one of the terrain's; MissionError naming the entry at fault."""
    from terrain_server.errors import TerrainInputError
    from terrain_server.threats import parse_threats
    try:
        own = parse_threats(mission.threats, grid, where=f"mission {mission.name}: threats")
    except TerrainInputError as exc:
        raise MissionError(str(exc)) from None
    clash = sorted({t.name for t in own} & {t.name for t in terrain_threats})
    if clash:
        raise MissionError(f"mission {mission.name}: threats: {clash} already named by the terrain's threats")
    return own


def _weights(section, where) -> Weights:
    """The mission's weights: each one it gives, the rest Weights' defaults (the one rule,
    whoever plans: the router node, router.offline, the batch engine)."""
    if section is None:
        section = {}
    if not isinstance(section, dict):
        raise MissionError(f"{where}: weights: expected a mapping of {', '.join(Weights.__dataclass_fields__)}")
    for k, v in section.items():
        if k not in Weights.__dataclass_fields__:
            raise MissionError(f"{where}: weights.{k}: unknown weight (known: {', '.join(Weights.__dataclass_fields__)})")
        if _num(v, f"{where}: weights.{k}") < 0:
            raise MissionError(f"{where}: weights.{k}: must be >= 0")
    weights = Weights(**{k: float(v) for k, v in section.items()})
    try:
        weights.validate()
    except PlanningError as exc:
        raise MissionError(f"{where}: {exc}") from None
    return weights


def _list(section, name, where):
    if section is None:
        return []
    if not isinstance(section, list):
        raise MissionError(f"{where}: {name}: expected a list")
    return section


def _threats(section, where):
    """Mission threats as dicts for terrain_server.threats.parse_threats (which checks them
    against the grid and reads `hidden`), and the names of the hidden ones (pop-up threats)."""
    entries, hidden = [], []
    for i, t in enumerate(_list(section, "threats", where)):
        if not isinstance(t, dict):
            raise MissionError(f"{where}: threats[{i}]: expected a mapping")
        entry = dict(t)
        entry.setdefault("name", f"mission_threat_{i}")
        h = entry.get("hidden", False)
        if not isinstance(h, bool):
            raise MissionError(f"{where}: threats[{i}].hidden: expected true or false, got {h!r}")
        if h:
            hidden.append(str(entry["name"]))
        entries.append(entry)
    return entries, tuple(hidden)


def _search_areas(section, sensor_range_m, position, where):
    """(k, 3) x, y, radius_m of the mission's `search_areas` list; position(entry, label)
    places an entry (x/y or lat/lon)."""
    areas = []
    for i, a in enumerate(_list(section, "search_areas", where)):
        if not isinstance(a, dict):
            raise MissionError(f"{where}: search_areas[{i}]: expected a mapping of x, y or lat, lon and radius_m")
        a = dict(a)
        label = a.pop(SOURCE_KEY, f"search_areas[{i}]")
        unknown = set(a) - set(POSITION_KEYS) - {"radius_m"}
        if unknown:
            raise MissionError(f"{where}: {label}.{sorted(unknown)[0]}: unknown field (known: x, y or lat, lon; radius_m)")
        r = _num(a.get("radius_m", 0.0), f"{where}: {label}.radius_m")
        # searched by passing its centre within sensor_range_m - radius_m: the whole area is then sensed
        if not 0 <= r < sensor_range_m:
            raise MissionError(f"{where}: {label}.radius_m: expected metres in [0, adaptive.sensor_range_m "
                               f"{sensor_range_m:g}), got {r:g} (a wider area is several areas)")
        areas.append((*position(a, label), r))
    return np.array(areas, dtype=float).reshape(-1, 3)


def _adaptive(section, where):
    if section is None:
        return Adaptive()
    if not isinstance(section, dict):
        raise MissionError(f"{where}: adaptive: expected a mapping of replan, attrition, sensor_range_m, seed")
    known = Adaptive.__dataclass_fields__
    for k in section:
        if k not in known:
            raise MissionError(f"{where}: adaptive.{k}: unknown setting (known: {', '.join(known)})")
    for k in ("replan", "attrition"):
        if k in section and not isinstance(section[k], bool):
            raise MissionError(f"{where}: adaptive.{k}: expected true or false, got {section[k]!r}")
    sensor = _num(section.get("sensor_range_m", Adaptive.sensor_range_m), f"{where}: adaptive.sensor_range_m")
    if sensor <= 0:
        raise MissionError(f"{where}: adaptive.sensor_range_m: expected metres > 0, got {sensor!r}")
    seed = section.get("seed", Adaptive.seed)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise MissionError(f"{where}: adaptive.seed: expected an integer >= 0, got {seed!r}")
    allocation = section.get("allocation", Adaptive.allocation)
    if allocation not in ALLOCATIONS:
        raise MissionError(f"{where}: adaptive.allocation: expected one of {', '.join(ALLOCATIONS)}, got {allocation!r}")
    return Adaptive(section.get("replan", True), section.get("attrition", False), sensor, seed, allocation)


def _comms(section, seed, where) -> Comms:
    """The comms: section (uav_agent.channel.Comms, its defaults and checks); its draws are
    seeded by adaptive.seed unless it gives its own seed."""
    if section is None:
        return replace(Comms(), seed=seed)
    if not isinstance(section, dict):
        raise MissionError(f"{where}: comms: expected a mapping of {', '.join(Comms.__dataclass_fields__)}")
    for k in section:
        if k not in Comms.__dataclass_fields__:
            raise MissionError(f"{where}: comms.{k}: unknown setting (known: {', '.join(Comms.__dataclass_fields__)})")
    for k in ("relay", "line_of_sight", "ground_station"):
        if k in section and not isinstance(section[k], bool):
            raise MissionError(f"{where}: comms.{k}: expected true or false, got {section[k]!r}")
    values = {k: v for k, v in section.items() if k not in ("relay", "line_of_sight", "ground_station", "seed")}
    for k, v in values.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise MissionError(f"{where}: comms.{k}: expected a number, got {v!r}")
    comms = replace(Comms(), seed=seed, **section)
    for name, what in comms.problems():
        raise MissionError(f"{where}: comms.{name}: {what}")
    return comms


def _event(entry, i, num_targets, subswarm_uavs, duration, where):
    label = f"{where}: events[{i}]"
    if not isinstance(entry, dict):
        raise MissionError(f"{label}: expected a mapping with kind and at_s or after_target")
    kind = entry.get("kind")
    if kind not in EVENT_KINDS:
        raise MissionError(f"{label}.kind: unknown kind {kind!r} (known: {', '.join(EVENT_KINDS)})")
    allowed = {"kind", "at_s", "after_target", EVENT_KINDS[kind]}
    for k in entry:
        if k not in allowed:
            raise MissionError(f"{label}.{k}: not a field of a {kind} event (fields: {', '.join(sorted(allowed))})")
    if ("at_s" in entry) == ("after_target" in entry):
        raise MissionError(f"{label}: give exactly one of at_s (sim time) or after_target (a target id)")
    at_s, after = math.nan, -1
    if "at_s" in entry:
        at_s = _num(entry["at_s"], f"{label}.at_s")
        if not 0 < at_s < duration:
            raise MissionError(f"{label}.at_s: {at_s:g} s is not within the mission's duration (0, {duration:g}) s")
    else:
        after = entry["after_target"]
        if isinstance(after, bool) or not isinstance(after, int) or not 0 <= after < num_targets:
            raise MissionError(f"{label}.after_target: expected a target id 0..{num_targets - 1}, got {after!r}")
    if kind == "lose_subswarm":
        s = entry.get("subswarm")
        if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s < len(subswarm_uavs):
            raise MissionError(f"{label}.subswarm: expected a sub-swarm 0..{len(subswarm_uavs) - 1}, got {s!r}")
        return Event(kind, at_s, after, subswarm=s)
    uavs = entry.get("uavs")
    total = sum(subswarm_uavs)
    if (not isinstance(uavs, list) or not uavs
            or any(isinstance(u, bool) or not isinstance(u, int) or not 0 <= u < total for u in uavs)):
        raise MissionError(f"{label}.uavs: expected a list of UAV ids 0..{total - 1}, got {uavs!r}")
    return Event(kind, at_s, after, uavs=tuple(sorted(set(uavs))))


def _time_on_target(section, num_targets, num_subswarms, where):
    """(targets, time) of `time_on_target: {targets: [ids], at: simultaneous | seconds}`."""
    if section is None:
        return (), math.nan
    where = f"{where}: time_on_target"
    if not isinstance(section, dict) or set(section) - {"targets", "at"} or "targets" not in section:
        raise MissionError(f"{where}: expected {{targets: [target ids], at: simultaneous or seconds}}")
    targets = section["targets"]
    if (not isinstance(targets, list) or len(targets) < 1
            or any(isinstance(t, bool) or not isinstance(t, int) or not 0 <= t < num_targets for t in targets)
            or len(set(targets)) != len(targets)):
        raise MissionError(f"{where}.targets: expected distinct target ids 0..{num_targets - 1}, got {targets!r}")
    if len(targets) > num_subswarms:
        raise MissionError(f"{where}.targets: {len(targets)} timed targets need as many sub-swarms, the mission "
                           f"has {num_subswarms} (each sub-swarm can be timed to one target)")
    at = section.get("at", "simultaneous")
    if at == "simultaneous":
        return tuple(targets), math.nan
    if isinstance(at, bool) or not isinstance(at, (int, float)) or not 0 < at < 1e7:
        raise MissionError(f"{where}.at: expected 'simultaneous' or a sim time in seconds > 0, got {at!r}")
    return tuple(targets), float(at)
