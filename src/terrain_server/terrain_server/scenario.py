"""Build the terrain, threats and layer parameters from plain settings (YAML or ROS params).

The same function serves the node, the command-line tools and the benchmarks, so a
setting means the same thing everywhere."""
from dataclasses import dataclass
import os

import yaml

from .dem import Terrain, load_dem, synthetic_fractal, synthetic_plateaus
from .errors import TerrainInputError
from .layers import LayerParams
from .threats import parse_threats

SYNTHETIC_SOURCES = ("synthetic", "fractal", "plateaus")


@dataclass
class TerrainSettings:
    source: str = "synthetic"       # "synthetic" / "fractal", "plateaus", or a DEM file path
    cell_size: float = 750.0        # metres
    synthetic_rows: int = 120
    synthetic_cols: int = 120
    synthetic_relief: float = 1200.0
    synthetic_base: float = 300.0
    synthetic_seed: int = 1
    threats_file: str = ""          # YAML file with a `threats:` list; "" = no threats
    clearance: float = 60.0
    hideability_radius: float = 7500.0
    observer_height: float = 2.0
    curvature_coeff: float = 0.75

    def layer_params(self) -> LayerParams:
        params = LayerParams(self.clearance, self.hideability_radius, self.observer_height,
                             self.curvature_coeff)
        params.validate()
        return params


def build_terrain(s: TerrainSettings) -> Terrain:
    if s.source in ("synthetic", "fractal"):
        return synthetic_fractal(s.synthetic_rows, s.synthetic_cols, s.cell_size,
                                 s.synthetic_relief, s.synthetic_base, seed=s.synthetic_seed)
    if s.source == "plateaus":
        return synthetic_plateaus(s.synthetic_rows, s.synthetic_cols, s.cell_size)
    if not s.source:
        raise TerrainInputError("terrain source: empty; give a DEM path or one of "
                                f"{', '.join(SYNTHETIC_SOURCES)}")
    return load_dem(os.path.expanduser(s.source), s.cell_size)


def load_threats(path: str, terrain: Terrain):
    if not path:
        return []
    if not os.path.isfile(path):
        raise TerrainInputError(f"threats_file: no such file: {path}")
    try:
        with open(path) as handle:
            doc = yaml.safe_load(handle)
    except yaml.YAMLError as exc:
        raise TerrainInputError(f"threats_file: {path} is not valid YAML ({exc})") from None
    if not isinstance(doc, dict) or "threats" not in doc:
        raise TerrainInputError(f"threats_file: {path} needs a top-level 'threats:' list")
    return parse_threats(doc["threats"], terrain.grid, where=f"{path}: threats")
