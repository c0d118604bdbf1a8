"""Compile every numba kernel into its on-disk cache once, at build time (tools/setup.sh runs
this after a build that changed a package with kernels), so that the first mission after a
set-up does not spend a minute compiling in each planner, agent host and report. Runs each
kernel once on a tiny problem of the argument types the nodes use."""
import time

import numpy as np


def main():
    t0 = time.perf_counter()
    from terrain_server.dem import synthetic_fractal
    from terrain_server.layers import LayerParams, compute_layers
    from terrain_server.threats import parse_threats
    terrain = synthetic_fractal(40, 40, 750.0, 800.0, 200.0, seed=3)
    threats = parse_threats([dict(name="w", x=15000.0, y=15000.0, antenna_height=10.0, detect_radius=8000.0,
                                  kill_radius=4000.0, lethality=0.5)], terrain.grid)
    layers = compute_layers(terrain, threats, LayerParams(hideability_radius=3000.0))

    from path_planner.planner import plan_triplet
    from path_planner.problem import PlannerSettings, Surface
    surface = Surface.from_layers(layers)
    tiny = PlannerSettings(population=10, generations=2)
    plan_triplet(surface, (3000.0, 4000.0), (15000.0, 20000.0), (25000.0, 6000.0), settings=tiny)
    plan_triplet(surface, (3000.0, 4000.0), (15000.0, 20000.0), (3000.0, 4000.0), settings=tiny)

    from router.gvr import Gvr, GvrSettings
    points = np.random.default_rng(1).uniform(0, 20000, size=(9, 2))
    D = np.hypot(*(points[:, None, :] - points[None, :, :]).transpose(2, 0, 1))
    Gvr(D, np.array([0] + [1] * 8), 3, GvrSettings(population=4), max_routes=3).run(generations=20)

    from uav_agent.agent import warm_up
    from uav_agent.batch import run_batch
    from uav_agent.formation import Formation
    from uav_agent.metrics import formation_metrics, swarm_metrics
    from uav_agent.swarm import build_swarm
    setup = build_swarm(Formation(NumInitUavs=12, percentPath=(50.0, 50.0)),
                        [[(0, 0), (3000, 0), (3000, 2000), (0, 0)], [(0, 0), (0, 3000), (-2000, 3000), (0, 0)]],
                        (terrain.elevation, terrain.grid))
    warm_up(setup)
    result = run_batch(setup, 30.0)
    ticks, position, heading, alive, _ = result.track.arrays()
    f = setup.formation
    swarm_metrics(ticks, position, heading, alive, setup.subswarm, setup.params, f.simTimeInterval,
                  f.sameSubswarmNeighbours)
    formation_metrics(ticks, position, alive, setup.subswarm, setup.layout.body, setup.params,
                      f.simTimeInterval, None, f.sameSubswarmNeighbours)
    print(f"setup: numba kernels compiled into their caches in {time.perf_counter() - t0:.0f} s", flush=True)


if __name__ == "__main__":
    main()
