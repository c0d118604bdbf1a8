"""Build the terrain, threats and layer parameters from plain settings (YAML or ROS params).

The same function serves the node, the command-line tools and the benchmarks, so a
setting means the same thing everywhere."""
import os
from dataclasses import dataclass, fields

import yaml

from .dem import FractalRecipe, Terrain, load_dem, synthetic_fractal, synthetic_plateaus
from .errors import TerrainInputError
from .layers import LayerParams
from .threats import parse_threats

SYNTHETIC_SOURCES = ("synthetic", "fractal", "plateaus")
PARAMETER_OF_FIELD = {"source": "terrain_source"}
FIELD_TEXT = {
    "source": "'synthetic' (seeded fractal), 'plateaus' (thesis 5.1.1) or a DEM file path",
    "cell_size": "planning grid cell size, metres",
    "synthetic_rows": "rows of a synthetic terrain",
    "synthetic_cols": "columns of a synthetic terrain",
    "synthetic_relief": "relief of the fractal terrain, metres",
    "synthetic_base": "lowest elevation of the fractal terrain, metres MSL",
    "synthetic_seed": "seed of the fractal terrain",
    "threats_file": "YAML file with a 'threats:' list; empty for none",
    "clearance": "set clearance of the vehicles, metres AGL",
    "hideability_radius": "hideability radius R, metres",
    "observer_height": "eye height of hideability observers, metres AGL",
    "curvature_coeff": "earth curvature/refraction coefficient (0.75 = radio horizon)",
    "layer_cache_dir": "directory of the layer cache; empty disables it",
}


@dataclass
class TerrainSettings:
    """The terrain server's settings; the synthetic terrain's defaults are its recipe's
    (dem.FractalRecipe), the layers' are LayerParams': one home each."""
    source: str = "synthetic"       # "synthetic" / "fractal", "plateaus", or a DEM file path
    cell_size: float = FractalRecipe.cell_size
    synthetic_rows: int = FractalRecipe.rows
    synthetic_cols: int = FractalRecipe.cols
    synthetic_relief: float = FractalRecipe.relief
    synthetic_base: float = FractalRecipe.base
    synthetic_seed: int = FractalRecipe.seed
    threats_file: str = ""          # YAML file with a `threats:` list; "" = no threats
    clearance: float = LayerParams.clearance
    hideability_radius: float = LayerParams.hideability_radius
    observer_height: float = LayerParams.observer_height
    curvature_coeff: float = LayerParams.curvature_coeff
    layer_cache_dir: str = "cache/terrain"

    @staticmethod
    def parameters() -> dict:
        """The node's parameter table: {name: (default, description)}, from these fields (the
        one home of every default); a field's parameter name is PARAMETER_OF_FIELD's or its own."""
        return {PARAMETER_OF_FIELD.get(f.name, f.name): (f.default, FIELD_TEXT[f.name]) for f in fields(TerrainSettings)}

    @staticmethod
    def from_parameters(values: dict) -> "TerrainSettings":
        """Settings from parameter values (a params file's section, the node's parameters),
        each cast to its field's type; other keys (frame_id) are left out."""
        kwargs = {}
        for f in fields(TerrainSettings):
            name = PARAMETER_OF_FIELD.get(f.name, f.name)
            if name in values:
                try:
                    kwargs[f.name] = type(f.default)(values[name])
                except (TypeError, ValueError):
                    raise TerrainInputError(f"{name}: expected a {type(f.default).__name__}, "
                                            f"got {values[name]!r}") from None
        return TerrainSettings(**kwargs)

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
