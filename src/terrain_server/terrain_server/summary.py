"""terrain_summary: build the layers from a terrain config file and print a summary.

Usage: terrain_summary [--config config/terrain.yaml] [--terrain PATH] [--json]"""
import argparse
import json
import sys
import time

import yaml

from swarm_contracts.exits import EXIT_BAD_INPUT, EXIT_OK

from .errors import TerrainInputError
from .layers import load_or_compute
from .params_file import ParamsFileError, read_parameters
from .scenario import TerrainSettings, build_terrain, load_threats


def settings_from_yaml(path, node_name="terrain_server"):
    """(TerrainSettings, its layer cache directory) of the terrain_server section of a ROS 2
    parameter file."""
    try:
        params = read_parameters(path, node_name)
    except ParamsFileError as exc:
        raise TerrainInputError(str(exc)) from None
    settings = TerrainSettings.from_parameters(params)
    return settings, settings.layer_cache_dir


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="config/terrain.yaml")
    parser.add_argument("--terrain", help="override terrain_source (a DEM path or 'synthetic')")
    parser.add_argument("--json", action="store_true", help="print one JSON line")
    args = parser.parse_args(argv)
    try:
        settings, cache_dir = settings_from_yaml(args.config)
        if args.terrain:
            settings.source = args.terrain
        t0 = time.perf_counter()
        terrain = build_terrain(settings)
        for note in terrain.notes:
            print(note)
        threats = load_threats(settings.threats_file, terrain)
        layers = load_or_compute(terrain, threats, settings.layer_params(), cache_dir, print)
    except (TerrainInputError, OSError, yaml.YAMLError) as exc:
        print(f"terrain_summary: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(layers.summary())
    if args.json:
        print(json.dumps(dict(grid=[layers.grid.rows, layers.grid.cols], cell_size=layers.grid.cell_size,
                              threats=len(layers.threats), hash=layers.content_hash,
                              seconds=round(time.perf_counter() - t0, 3))))
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
