"""A study's draws: what draw k draws (seeded by the study's seed and k alone, so draw k is
the same flight on any machine, for every policy and sweep point: common random numbers),
and the mission document it is flown on (a complete mission: `make mission` flies it)."""
import copy
import json
import math
from dataclasses import dataclass

import numpy as np

SEED_RANGE = 2 ** 31 - 1


@dataclass(frozen=True)
class Draw:
    k: int
    seed: int                       # adaptive.seed: the attrition's draws
    lose_subswarm: int = -1         # the sub-swarm lost (-1: none)
    lose_at_s: float = float("nan")
    opportunities: tuple = ()       # (area, radius fraction, angle fraction) of each target of opportunity


def draw_of(study, k: int, subswarms: int) -> Draw:
    """Draw k of the study on a mission of `subswarms` sub-swarms. The same random numbers
    are taken whatever is drawn, so a draw does not depend on the draw: section's other
    entries nor on the sub-swarm count beyond the index it picks."""
    rng = np.random.default_rng([study.seed, k])
    seed = int(rng.integers(0, SEED_RANGE))
    happens, which, when = rng.random(3)
    found = ()
    extra = study.draw.targets_of_opportunity
    if extra is not None:
        least, most = extra.count
        how_many = least + min(int(rng.random() * (most - least + 1)), most - least)
        found = tuple(tuple(float(v) for v in rng.random(3)) for _ in range(most))[:how_many]
    lose = study.draw.lose_subswarm
    if lose is None or happens >= lose.probability:
        return Draw(k, seed, opportunities=found)
    earliest, latest = lose.at_s
    return Draw(k, seed, min(int(which * subswarms), subswarms - 1),
                round(float(earliest + when * (latest - earliest)), 1), found)


def set_key(doc: dict, dotted: str, value) -> dict:
    """A copy of the mission document with `dotted` (e.g. vehicles.capacity) set to value."""
    out = copy.deepcopy(doc)
    *path, last = dotted.split(".")
    here = out
    for key in path:
        here = here.setdefault(key, {})
        if not isinstance(here, dict):
            raise ValueError(f"{dotted}: {key} is not a section of the mission")
    here[last] = value
    return out


def point_doc(doc: dict, point: dict) -> dict:
    for key, value in point.items():
        doc = set_key(doc, key, value)
    return doc


def drawn_doc(doc: dict, draw: Draw, spec, policy: str) -> dict:
    """The mission document of one draw (spec: the study's DrawSpec) flown by `policy`: the
    attrition and its seed, the lost sub-swarm as a scripted event, the targets of
    opportunity as hidden targets, the policy's adaptive settings."""
    out = copy.deepcopy(doc)
    adaptive = dict(out.get("adaptive") or {})
    adaptive["seed"] = draw.seed
    adaptive["attrition"] = bool(spec.attrition or adaptive.get("attrition", False))
    if policy == "frozen":
        adaptive["replan"] = False
    elif policy == "consensus":
        adaptive["allocation"] = "consensus"
    out["adaptive"] = adaptive
    if draw.lose_subswarm >= 0:
        out["events"] = list(out.get("events") or []) + [
            dict(kind="lose_subswarm", subswarm=draw.lose_subswarm, at_s=draw.lose_at_s)]
    if draw.opportunities:
        value = spec.targets_of_opportunity.value
        out["targets"] = list(out["targets"]) + [dict(opportunity(out["search_areas"], *u), hidden=True, value=value)
                                                 for u in draw.opportunities]
    return out


METRES_PER_DEGREE = 111320.0       # of latitude (and of longitude at the equator)


def opportunity(areas, which, radius, angle) -> dict:
    """A point uniform within the search area `which` (a fraction of the list) picks: x/y map
    metres, or lat/lon degrees for an area given so (metres turned into degrees locally)."""
    area = areas[min(int(which * len(areas)), len(areas) - 1)]
    r, a = area.get("radius_m", 0.0) * math.sqrt(radius), 2.0 * math.pi * angle
    dx, dy = r * math.cos(a), r * math.sin(a)
    if "lat" in area:
        lat = float(area["lat"])
        return dict(lat=round(lat + dy / METRES_PER_DEGREE, 7),
                    lon=round(float(area["lon"]) + dx / (METRES_PER_DEGREE * math.cos(math.radians(lat))), 7))
    return dict(x=round(float(area["x"]) + dx, 1), y=round(float(area["y"]) + dy, 1))


def point_label(point: dict) -> str:
    """A sweep point as a stable text (the table's `point` column): '' without a sweep."""
    return json.dumps(point, sort_keys=True) if point else ""


def draw_id(mission: str, policy: str, point: dict, k: int) -> str:
    """The key of a row: each draw of each mission, policy and point is written once."""
    return f"{mission}|{policy}|{point_label(point)}|{k}"


def parse_draw_id(text: str) -> tuple:
    """(mission, policy, point dict, k) of a draw id (draw_id's text); ValueError if it is none."""
    parts = text.split("|")
    if len(parts) != 4 or not parts[3].isdigit():
        raise ValueError(f"{text!r} is not a draw id (MISSION|POLICY|POINT|K, the table's draw_id)")
    mission, policy, point, k = parts
    return mission, policy, json.loads(point) if point else {}, int(k)
