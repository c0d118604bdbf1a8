"""solve: the GVR router on a CVRPLIB instance (Euclidean costs, rounded per edge).

Usage: solve --instance A-n32-k5.vrp --time-limit 10 --seed 1   (prints one JSON object)
       solve --instance A-n32-k5.vrp --vehicles 5                 (CVRPLIB's fixed fleet, k)"""
import argparse
import json
import sys
import time

from swarm_contracts.exits import EXIT_BAD_INPUT, EXIT_OK

from .cvrplib import InstanceError, read_vrp, rounded_distances
from .gvr import Gvr, GvrSettings, feasible


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instance", required=True, help="CVRPLIB .vrp file (EUC_2D)")
    parser.add_argument("--time-limit", type=float, default=10.0, help="seconds")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--population", type=int, default=GvrSettings.population)
    parser.add_argument("--vehicles", type=int, help="at most this many routes (default: free)")
    args = parser.parse_args(argv)
    if not args.time_limit > 0:
        print("solve: error: --time-limit must be > 0 seconds", file=sys.stderr)
        return EXIT_BAD_INPUT
    if args.vehicles is not None and args.vehicles < 1:
        print("solve: error: --vehicles must be >= 1", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        instance = read_vrp(args.instance)
        t0 = time.perf_counter()
        D = rounded_distances(instance.coords)
        router = Gvr(D, instance.demand, instance.capacity, GvrSettings(population=args.population),
                     seed=args.seed, max_routes=args.vehicles)
    except (InstanceError, ValueError) as exc:
        print(f"solve: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    result = router.run(time_limit=args.time_limit)
    routes = [[int(c) for c in r] for r in result.best.routes]
    print(json.dumps(dict(instance=instance.name, cost=int(round(result.best.cost)), routes=routes,
                          vehicles=len(routes), time_s=round(time.perf_counter() - t0, 3),
                          generations=result.generations,
                          feasible=feasible(routes, instance.demand, instance.capacity, instance.customers,
                                            args.vehicles))))
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
