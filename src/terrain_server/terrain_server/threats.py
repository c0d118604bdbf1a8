"""Air-defence threats: parsing and validation against a grid."""
from dataclasses import asdict, dataclass

import numpy as np

from .errors import TerrainInputError
from .geo import MapFrame, position_of
from .grid import Grid


@dataclass(frozen=True)
class Threat:
    name: str
    x: float                  # map frame, metres
    y: float
    antenna_height: float     # metres above ground
    detect_radius: float      # metres
    kill_radius: float        # metres
    lethality: float          # [0, 1]
    hidden: bool = False      # a pop-up threat: unknown to the plan until a UAV it sees reveals it

    def as_dict(self):
        return asdict(self)

    def layer_dict(self):
        """What decides the threat's layers (hidden does not: it decides who knows them)."""
        return {k: v for k, v in asdict(self).items() if k != "hidden"}


REQUIRED = ("antenna_height", "detect_radius", "kill_radius", "lethality")


def parse_threats(entries, grid: Grid, where: str = "threats"):
    """Build threats from a list of dicts: name, x/y (map metres) or lat/lon (WGS84 degrees,
    on a georeferenced grid), antenna_height, detect_radius, kill_radius (metres), lethality.
    Raises TerrainInputError naming the entry and field at fault."""
    if entries is None:
        return []
    if not isinstance(entries, list):
        raise TerrainInputError(f"{where}: expected a list of threats, got {type(entries).__name__}")
    threats = []
    frame = MapFrame.of(grid)
    for i, entry in enumerate(entries):
        label = f"{where}[{i}]"
        if not isinstance(entry, dict):
            raise TerrainInputError(f"{label}: expected a mapping, got {type(entry).__name__}")
        name = str(entry.get("name", f"threat_{i}"))
        label = f"{where}[{i}] ({name})"
        values = {}
        for key in REQUIRED:
            if key not in entry:
                raise TerrainInputError(f"{label}: missing '{key}'")
            values[key] = _number(entry[key], f"{label}.{key}")
        if values["detect_radius"] <= 0:
            raise TerrainInputError(f"{label}.detect_radius: must be > 0 m, got {values['detect_radius']}")
        if values["kill_radius"] <= 0:
            raise TerrainInputError(f"{label}.kill_radius: must be > 0 m, got {values['kill_radius']}")
        if values["kill_radius"] > values["detect_radius"]:
            raise TerrainInputError(f"{label}.kill_radius: {values['kill_radius']} m exceeds "
                                    f"detect_radius {values['detect_radius']} m")
        if values["antenna_height"] < 0:
            raise TerrainInputError(f"{label}.antenna_height: must be >= 0 m, got {values['antenna_height']}")
        if not 0.0 <= values["lethality"] <= 1.0:
            raise TerrainInputError(f"{label}.lethality: must be in [0, 1], got {values['lethality']}")
        hidden = entry.get("hidden", False)
        if not isinstance(hidden, bool):
            raise TerrainInputError(f"{label}.hidden: expected true or false, got {hidden!r}")
        x, y = position_of(entry, label, frame, grid)
        threats.append(Threat(name=name, x=x, y=y, hidden=hidden, **values))
    names = [t.name for t in threats]
    if len(set(names)) != len(names):
        raise TerrainInputError(f"{where}: threat names must be unique, got {names}")
    return threats


def _number(value, label):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TerrainInputError(f"{label}: expected a number, got {value!r}")
    value = float(value)
    if not np.isfinite(value):
        raise TerrainInputError(f"{label}: must be finite, got {value}")
    return value
