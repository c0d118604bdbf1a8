"""plan: plan one triplet from the command line; JSON out, and a PNG of the route and front.

Example:
  plan --terrain-config config/terrain.yaml --start 5000 20000 --mid 45000 60000 --end 85000 30000 \\
       --png out/plan.png"""
import argparse
import json
import sys

from swarm_contracts.exits import EXIT_BAD_INPUT, EXIT_OK
from terrain_server.errors import TerrainInputError
from terrain_server.layers import load_or_compute
from terrain_server.scenario import build_terrain, load_threats
from terrain_server.summary import settings_from_yaml

from .config import load_planner_yaml
from .planner import plan_triplet
from .problem import PlanningError, Surface, Weights


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    parser.add_argument("--terrain-config", default="config/terrain.yaml")
    parser.add_argument("--planner-config", default="config/planner.yaml")
    parser.add_argument("--terrain", help="override terrain_source (DEM path, 'synthetic' or 'plateaus')")
    for name in ("start", "mid", "end"):
        parser.add_argument(f"--{name}", type=float, nargs=2, required=True, metavar=("X", "Y"),
                            help=f"{name} point, map metres (east, north)")
    parser.add_argument("--weights", type=float, nargs=5, metavar=("ALPHA", "BETA", "DELTA", "LAMBDA", "OMEGA"))
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--population", type=int)
    parser.add_argument("--generations", type=int)
    parser.add_argument("--png", help="write the route and Pareto front figure here")
    args = parser.parse_args(argv)
    try:
        terrain_settings, cache_dir = settings_from_yaml(args.terrain_config)
        if args.terrain:
            terrain_settings.source = args.terrain
        terrain = build_terrain(terrain_settings)
        layers = load_or_compute(terrain, load_threats(terrain_settings.threats_file, terrain),
                                 terrain_settings.layer_params(), cache_dir)
        settings, vehicle, weights = load_planner_yaml(args.planner_config)
        if args.weights:
            weights = Weights(*args.weights)
        if args.population:
            settings.population = args.population
        if args.generations:
            settings.generations = args.generations
        surface = Surface.from_layers(layers)
        points = (tuple(args.start), tuple(args.mid), tuple(args.end))
        triplet = plan_triplet(surface, *points, weights, vehicle, settings, args.seed)
    except (TerrainInputError, PlanningError, OSError) as exc:
        print(f"plan: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if args.png:
        from .plots import route_and_front
        route_and_front(args.png, layers, triplet, points)
    keys = ("path", "climb", "detect", "kill", "terrain")
    print(json.dumps(dict(
        waypoints=triplet.chosen.waypoints.round(1).tolist(), mid_index=triplet.chosen.mid_index,
        measures=dict(zip(keys, triplet.chosen.measures.round(3).tolist())),
        half_measures=dict(zip(keys, triplet.half_measures.round(3).tolist())),
        cost=triplet.cost, risk=triplet.risk, full_cost=triplet.full_cost, half_cost=triplet.half_cost,
        pareto=[dict(cost=p.cost, risk=p.risk, measures=dict(zip(keys, p.measures.round(3).tolist())),
                     waypoints=p.waypoints.round(1).tolist()) for p in triplet.pareto],
        solve_time_s=round(triplet.solve_time_s, 4), seed=args.seed, png=args.png)))
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
