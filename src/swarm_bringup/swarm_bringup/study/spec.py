"""A study file (YAML): the missions, the draws, the policies and the sweep, every entry
checked before anything is flown (StudyError names the entry at fault)."""
import itertools
import math
import os
from dataclasses import dataclass, field

import yaml

from ..adaptive import POLICIES

SECTIONS = ("name", "seed", "missions", "draws", "policies", "draw", "sweep")
DRAWN = ("attrition", "lose_subswarm", "targets_of_opportunity")
MISSION_KEYS = ("mission", "terrain")


class StudyError(ValueError):
    pass


@dataclass(frozen=True)
class LoseSubswarm:
    """draw.lose_subswarm: with `probability`, one sub-swarm (drawn) lost at a time drawn
    uniformly within at_s."""
    probability: float
    at_s: tuple                     # (earliest, latest) sim seconds


@dataclass(frozen=True)
class Opportunities:
    """draw.targets_of_opportunity: `count` hidden targets (drawn in [least, most]) of `value`,
    each placed uniformly within one of the mission's search areas (drawn)."""
    count: tuple                    # (least, most)
    value: float = 1.0


@dataclass(frozen=True)
class DrawSpec:
    """The draw: section: what each draw draws (seeded by the study's seed and the draw id)."""
    attrition: bool = False
    lose_subswarm: LoseSubswarm = None
    targets_of_opportunity: Opportunities = None


@dataclass(frozen=True)
class StudyMission:
    path: str                       # the mission file (YAML or GeoJSON), absolute
    terrain: str = ""               # a DEM instead of the mission's terrain (absolute), or ""

    @property
    def label(self) -> str:
        return os.path.splitext(os.path.basename(self.path))[0]


@dataclass(frozen=True)
class Study:
    name: str
    path: str
    missions: tuple
    draws: int
    policies: tuple
    draw: DrawSpec
    sweep: dict = field(default_factory=dict)   # dotted mission key -> list of values
    seed: int = 0

    def points(self) -> list:
        """Every sweep point, a dict of dotted key -> value (one empty point without a sweep)."""
        keys = list(self.sweep)
        return [dict(zip(keys, values)) for values in itertools.product(*(self.sweep[k] for k in keys))]


def load_study(path) -> Study:
    where = f"study {path}"
    try:
        with open(path) as handle:
            doc = yaml.safe_load(handle)
    except OSError as exc:
        raise StudyError(f"{where}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise StudyError(f"{where}: not valid YAML ({exc})") from None
    if not isinstance(doc, dict):
        raise StudyError(f"{where}: expected a mapping at the top level")
    for key in doc:
        if key not in SECTIONS:
            raise StudyError(f"{where}: {key}: unknown entry (known: {', '.join(SECTIONS)})")
    for key in ("name", "missions", "draws", "policies"):
        if key not in doc:
            raise StudyError(f"{where}: {key}: missing")
    name = doc["name"]
    if not isinstance(name, str) or not name or "/" in name:
        raise StudyError(f"{where}: name: expected a name (no '/'), got {name!r}")
    base = os.path.dirname(os.path.abspath(path))
    return Study(name, os.path.abspath(path), _missions(doc["missions"], base, where),
                 _int(doc["draws"], f"{where}: draws", least=1), _policies(doc["policies"], where),
                 _draw(doc.get("draw"), where), _sweep(doc.get("sweep"), where),
                 _int(doc.get("seed", 0), f"{where}: seed", least=0))


def _int(value, where, least):
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        raise StudyError(f"{where}: expected an integer >= {least}, got {value!r}")
    return value


def _missions(section, base, where):
    if not isinstance(section, list) or not section:
        raise StudyError(f"{where}: missions: expected a list of {{mission: FILE, terrain: DEM}}")
    out = []
    for i, entry in enumerate(section):
        label = f"{where}: missions[{i}]"
        if not isinstance(entry, dict) or "mission" not in entry:
            raise StudyError(f"{label}: expected a mapping with mission: FILE (and terrain: DEM)")
        for key in entry:
            if key not in MISSION_KEYS:
                raise StudyError(f"{label}.{key}: unknown entry (known: {', '.join(MISSION_KEYS)})")
        files = {k: os.path.normpath(os.path.join(base, str(entry[k]))) for k in MISSION_KEYS if entry.get(k)}
        for key, file in files.items():
            if not os.path.isfile(file):
                raise StudyError(f"{label}.{key}: {entry[key]}: no such file (relative to the study file)")
        out.append(StudyMission(files["mission"], files.get("terrain", "")))
    labels = [m.label for m in out]
    if len(set(labels)) != len(labels):
        raise StudyError(f"{where}: missions: two missions of one name ({', '.join(labels)}): rename one file")
    return tuple(out)


def _policies(section, where):
    if not isinstance(section, list) or not section or any(p not in POLICIES for p in section):
        raise StudyError(f"{where}: policies: expected a list of {', '.join(POLICIES)}, got {section!r}")
    if len(set(section)) != len(section):
        raise StudyError(f"{where}: policies: {section!r} names one policy twice")
    return tuple(section)


def _draw(section, where):
    if section is None:
        return DrawSpec()
    if not isinstance(section, dict):
        raise StudyError(f"{where}: draw: expected a mapping of attrition, lose_subswarm")
    for key in section:
        if key not in DRAWN:
            raise StudyError(f"{where}: draw.{key}: unknown entry (known: {', '.join(DRAWN)})")
    attrition = section.get("attrition", False)
    if not isinstance(attrition, bool):
        raise StudyError(f"{where}: draw.attrition: expected true or false, got {attrition!r}")
    lose = section.get("lose_subswarm")
    if lose is not None:
        label = f"{where}: draw.lose_subswarm"
        if not isinstance(lose, dict) or set(lose) - {"probability", "at_s"} or "at_s" not in lose:
            raise StudyError(f"{label}: expected {{probability: P, at_s: [EARLIEST, LATEST]}}, got {lose!r}")
        p = lose.get("probability", 1.0)
        if isinstance(p, bool) or not isinstance(p, (int, float)) or not 0.0 <= p <= 1.0:
            raise StudyError(f"{label}.probability: expected a number in [0, 1], got {p!r}")
        at = lose["at_s"]
        if (not isinstance(at, list) or len(at) != 2 or any(isinstance(t, bool) or not isinstance(t, (int, float))
                                                            or not math.isfinite(t) for t in at)
                or not 0 < at[0] <= at[1]):
            raise StudyError(f"{label}.at_s: expected [EARLIEST, LATEST] sim seconds, 0 < EARLIEST <= LATEST, "
                             f"got {at!r}")
        lose = LoseSubswarm(float(p), (float(at[0]), float(at[1])))
    return DrawSpec(attrition, lose, _opportunities(section.get("targets_of_opportunity"), where))


def _opportunities(section, where):
    if section is None:
        return None
    label = f"{where}: draw.targets_of_opportunity"
    if not isinstance(section, dict) or set(section) - {"count", "value"} or "count" not in section:
        raise StudyError(f"{label}: expected {{count: N or [LEAST, MOST], value: V}}, got {section!r}")
    count = section["count"]
    count = [count, count] if isinstance(count, int) and not isinstance(count, bool) else count
    if (not isinstance(count, list) or len(count) != 2 or any(isinstance(c, bool) or not isinstance(c, int)
                                                             for c in count) or not 0 <= count[0] <= count[1]):
        raise StudyError(f"{label}.count: expected N or [LEAST, MOST], 0 <= LEAST <= MOST, got {section['count']!r}")
    value = section.get("value", 1.0)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise StudyError(f"{label}.value: expected a number > 0, got {value!r}")
    return Opportunities((count[0], count[1]), float(value))


def _sweep(section, where):
    if section is None:
        return {}
    if not isinstance(section, dict):
        raise StudyError(f"{where}: sweep: expected a mapping of a mission's dotted key to its values")
    out = {}
    for key, values in section.items():
        label = f"{where}: sweep.{key}"
        if not isinstance(key, str) or not all(key.split(".")):
            raise StudyError(f"{label}: expected a mission's dotted key, e.g. vehicles.capacity")
        if isinstance(values, dict):
            values = _range(values, label)
        if not isinstance(values, list) or not values:
            raise StudyError(f"{label}: expected a list of values or {{from: A, to: B, step: S}}, got {values!r}")
        out[key] = values
    return out


def _range(section, label):
    if set(section) != {"from", "to", "step"} or any(
            isinstance(v, bool) or not isinstance(v, (int, float)) for v in section.values()):
        raise StudyError(f"{label}: expected {{from: A, to: B, step: S}} numbers, got {section!r}")
    start, stop, step = section["from"], section["to"], section["step"]
    if step <= 0 or stop < start:
        raise StudyError(f"{label}: expected from <= to and step > 0, got {section!r}")
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    as_int = all(isinstance(v, int) for v in section.values())
    return [start + i * step if as_int else round(start + i * step, 12) for i in range(count)]
