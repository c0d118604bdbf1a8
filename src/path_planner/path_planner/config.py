"""Planner parameters: names, defaults and meaning, shared by the node and the CLI."""
import dataclasses
import hashlib
import json
import math

from swarm_contracts import names, timeouts
from terrain_server.params_file import ParamsFileError, read_parameters
from uav_agent.formation import Formation

from .problem import PlannerSettings, PlanningError, VehicleModel, Weights


def _default(cls, name):
    """A dataclass field's default (a tuple as a list, as ROS parameters take it)."""
    default = {f.name: f for f in dataclasses.fields(cls)}[name].default
    return list(default) if isinstance(default, tuple) else default


# What each parameter means; the defaults are the dataclasses' own (problem.py), the one home.
SETTINGS_TEXT = {
    "population": "MOEA population size",
    "generations": "MOEA generations",
    "p_add": "probability of the add mutation",
    "p_delete": "probability of the delete mutation",
    "p_alter": "probability of the alter mutation",
    "init_spread": "initial random points within +- this many cells of leg midpoints",
    "cells_per_init_point": "one initial random point per this many cells of distance",
    "alter_cells": "bound of the alter displacement, cells",
    "selection_quota": "members selected from each quintile, best first",
    "archive_size": "capacity of the Pareto archive",
    "selection_rule": "path handed to the router: min_weighted, min_cost or min_risk",
    "explore": "exploratory operator: none, segment_replace or migrants",
    "explore_rate": "share of offspring made by the exploratory operator",
    "polish_passes": "passes of local search on the best weighted paths after the MOEA (0: none)",
    "polish_paths": "how many of the best weighted archive paths are polished",
    "polish_reach": "local search moves waypoints by up to this many cells",
    "guide_factor": "seed the first population with the lattice path on the planning grid (1) or on a grid "
                    "this many times coarser (0: off)",
    "guide_margin": "the guide's search box: the triplet's box + this many cells",
    "guide_reach": "the guide's lattice moves: 1 = 8 headings, 2 = 16, 3 = 32",
    "knee_guides": "more guide paths: the lattice optimum with the risk weights x each factor (the front's knee, "
                   "its low-cost side; ~1.5 ms each); [0.0]: none",
}
WEIGHTS_TEXT = {
    "alpha": "default weight of PATH (per metre)",
    "beta": "default weight of CLIMB (per metre)",
    "delta": "default weight of DETECT (per seen cell)",
    "lambda_kill": "default weight of KILL (per lethality-weighted cell)",
    "omega": "default weight of TERRAIN (per observer)",
}
PARAMETERS = {
    "terrain_service": (names.GET_TERRAIN, "GetTerrain service to fetch layers from"),
    "terrain_timeout": (timeouts.TERRAIN_S, "seconds to wait for the terrain server at start-up"),
    **{name: (_default(PlannerSettings, name), text) for name, text in SETTINGS_TEXT.items()},
    # the vehicle is the formation's (config/formation.yaml, or the mission's merged one)
    "uavSpeed": (Formation.uavSpeed, "formation: cruise speed, m/s (the planner's turn radius and least leg)"),
    "maxBank": (Formation.maxBank, "formation: bank limit, degrees (the planner's turn radius and least leg)"),
    "turn_limit_deg": (round(math.degrees(VehicleModel.turn_limit), 9),
                       "largest heading change at a waypoint, degrees"),
    **{name: (_default(Weights, name), text) for name, text in WEIGHTS_TEXT.items()},
}
TUPLE_SETTINGS = ("selection_quota", "knee_guides")
SETTINGS_KEYS = tuple(k for k in SETTINGS_TEXT if k not in TUPLE_SETTINGS)


def planner_config(params: dict):
    """(PlannerSettings, VehicleModel, Weights) from parameter values, validated."""
    p = {key: default for key, (default, _) in PARAMETERS.items()}
    unknown = set(params) - set(p)
    if unknown:
        raise PlanningError(f"unknown planner parameter(s): {', '.join(sorted(unknown))}")
    p.update(params)
    settings = PlannerSettings(selection_quota=tuple(p["selection_quota"]),
                               knee_guides=tuple(float(k) for k in p["knee_guides"]),
                               **{k: p[k] for k in SETTINGS_KEYS})
    vehicle = VehicleModel(float(p["uavSpeed"]), math.radians(p["maxBank"]), math.radians(p["turn_limit_deg"]))
    weights = Weights(**{k: float(p[k]) for k in WEIGHTS_TEXT})
    settings.validate()
    vehicle.validate()
    weights.validate()
    return settings, vehicle, weights


# Bump when a change of the planner alters its result for the same settings, goal and seed:
# routers key their persisted triplet costs by settings_hash.
ALGORITHM_VERSION = 5


def settings_hash(settings, vehicle) -> str:
    """Hash of everything besides the goal that decides a planner's result: the MOEA settings,
    the vehicle model and the algorithm version. Planners announce it; a router keys its
    triplet cache by it and refuses a pool whose planners disagree."""
    material = dict(settings=dataclasses.asdict(settings), vehicle=dataclasses.asdict(vehicle),
                    algorithm=ALGORITHM_VERSION)
    return hashlib.sha256(json.dumps(material, sort_keys=True).encode()).hexdigest()[:16]


def load_planner_yaml(path, formation=None):
    """(PlannerSettings, VehicleModel, Weights) of the `/**` (or first) ros__parameters
    section of a planner parameter file; the vehicle that of `formation` (a uav_agent
    Formation: the one the mission flies) when given."""
    try:
        params = read_parameters(path)
    except ParamsFileError as exc:
        raise PlanningError(f"planner config: {exc}") from None
    for key in ("terrain_service", "terrain_timeout"):
        params.pop(key, None)
    if formation is not None:
        params.update(uavSpeed=float(formation.uavSpeed), maxBank=float(formation.maxBank))
    return planner_config(params)
