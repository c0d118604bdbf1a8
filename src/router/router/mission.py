"""Mission files (config/missions/*.yaml): depot, targets and demands, capacity,
sub-swarm sizes, planner weights, router settings. Errors name the file and the field."""
from dataclasses import dataclass, field
import math

import numpy as np
import yaml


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
    weights: dict
    router: dict = field(default_factory=dict)
    target_radius_m: float = 150.0   # a target is reached when a UAV of its sub-swarm passes this near
    tot_targets: tuple = ()          # time on target (thesis 7.2): these targets' sub-swarms are timed
    tot_time_s: float = math.nan     # their first UAVs arrive at this sim time (nan: all together)

    @property
    def fleet(self) -> dict:
        """The Gvr's fleet constraints of this mission: one route per sub-swarm at most, the
        timed targets on different routes (Gvr customer ids are target ids + 1)."""
        return dict(max_routes=len(self.subswarm_uavs), apart=[t + 1 for t in self.tot_targets])

    @property
    def points(self):
        """(n + 1, 2): the depot, then the targets; index = node id."""
        return np.vstack([np.asarray(self.depot, float)[None, :], self.targets])


ROUTER_KEYS = {"population": 2, "generations": 0, "seed": 0, "turn_moves": 0}   # each with its least value
TURN_MOVES = 3      # default router.turn_moves: turn-search candidates bought per child (0: none)


def _num(value, where):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise MissionError(f"{where}: expected a finite number, got {value!r}")
    return float(value)


def load_mission(path) -> Mission:
    try:
        with open(path) as handle:
            doc = yaml.safe_load(handle)
    except OSError as exc:
        raise MissionError(f"mission {path}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise MissionError(f"mission {path}: not valid YAML ({exc})") from None
    if not isinstance(doc, dict):
        raise MissionError(f"mission {path}: expected a mapping at the top level")
    where = f"mission {path}"
    for key in ("name", "depot", "targets", "vehicles", "subswarm_uavs"):
        if key not in doc:
            raise MissionError(f"{where}: missing '{key}'")
    depot = doc["depot"]
    if not isinstance(depot, dict):
        raise MissionError(f"{where}: depot: expected {{x: .., y: ..}}")
    depot_xy = (_num(depot.get("x"), f"{where}: depot.x"), _num(depot.get("y"), f"{where}: depot.y"))
    targets = doc["targets"]
    if not isinstance(targets, list) or not targets:
        raise MissionError(f"{where}: targets: expected a non-empty list")
    xy, demand = [], [0]
    for i, t in enumerate(targets):
        if not isinstance(t, dict):
            raise MissionError(f"{where}: targets[{i}]: expected a mapping")
        xy.append((_num(t.get("x"), f"{where}: targets[{i}].x"), _num(t.get("y"), f"{where}: targets[{i}].y")))
        d = t.get("demand", 1)
        if isinstance(d, bool) or not isinstance(d, int) or d < 1:
            raise MissionError(f"{where}: targets[{i}].demand: expected an integer >= 1, got {d!r}")
        demand.append(d)
    vehicles = doc["vehicles"]
    capacity = vehicles.get("capacity") if isinstance(vehicles, dict) else None
    if isinstance(capacity, bool) or not isinstance(capacity, int) or capacity < 1:
        raise MissionError(f"{where}: vehicles.capacity: expected an integer >= 1, got {capacity!r}")
    if max(demand) > capacity:
        raise MissionError(f"{where}: a target's demand {max(demand)} exceeds vehicles.capacity {capacity}")
    uavs = doc["subswarm_uavs"]
    if not isinstance(uavs, list) or not uavs or any(isinstance(u, bool) or not isinstance(u, int) or u < 1 for u in uavs):
        raise MissionError(f"{where}: subswarm_uavs: expected a list of integers >= 1, got {uavs!r}")
    if sum(demand) > capacity * len(uavs):
        raise MissionError(f"{where}: the targets' demand {sum(demand)} exceeds what {len(uavs)} sub-swarms "
                           f"(subswarm_uavs) x vehicles.capacity {capacity} can serve ({capacity * len(uavs)})")
    weights = doc.get("weights", {})
    if not isinstance(weights, dict):
        raise MissionError(f"{where}: weights: expected a mapping")
    for k, v in weights.items():
        if k not in ("alpha", "beta", "delta", "lambda_kill", "omega"):
            raise MissionError(f"{where}: weights.{k}: unknown weight")
        if _num(v, f"{where}: weights.{k}") < 0:
            raise MissionError(f"{where}: weights.{k}: must be >= 0")
    router = doc.get("router") or {}
    if not isinstance(router, dict):
        raise MissionError(f"{where}: router: expected a mapping of population, generations, seed, turn_moves")
    for k, v in router.items():
        if k not in ROUTER_KEYS:
            raise MissionError(f"{where}: router.{k}: unknown setting (known: {', '.join(ROUTER_KEYS)})")
        if isinstance(v, bool) or not isinstance(v, int) or not ROUTER_KEYS[k] <= v <= 10**9:
            raise MissionError(f"{where}: router.{k}: expected an integer >= {ROUTER_KEYS[k]}, got {v!r}")
    if not isinstance(doc["name"], str) or not doc["name"]:
        raise MissionError(f"{where}: name: expected a non-empty string, got {doc['name']!r}")
    radius = doc.get("target_radius_m", 150.0)
    if isinstance(radius, bool) or not isinstance(radius, (int, float)) or not 0 < radius < 1e5:
        raise MissionError(f"{where}: target_radius_m: expected metres > 0, got {radius!r}")
    tot_targets, tot_time = _time_on_target(doc.get("time_on_target"), len(xy), len(uavs), where)
    return Mission(doc["name"], depot_xy, np.array(xy), np.array(demand, np.int64), capacity, uavs,
                   {k: float(v) for k, v in weights.items()}, dict(router), float(radius), tot_targets, tot_time)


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
