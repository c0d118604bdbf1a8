"""The default mission reaches every target: routed by the router's rules (router.offline:
its triplets planned in process by the planner core), flown by the batch engine (the agents'
step), and accounted for by the recorder's rule (swarm_bringup.outcome)."""
import os

import numpy as np

from path_planner.config import load_planner_yaml
from path_planner.problem import Surface
from router.mission import load_mission
from router.offline import route_mission, swarm_routes
from swarm_bringup.outcome import MODE_FINISHED, Accounting
from terrain_server.layers import load_or_compute
from terrain_server.scenario import build_terrain, load_threats
from terrain_server.summary import settings_from_yaml
from uav_agent import model as m
from uav_agent.batch import run_batch
from uav_agent.formation import load_formation
from uav_agent.swarm import build_swarm

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


def test_every_target_of_the_default_mission_is_reached_and_every_uav_comes_home(tmp_path):
    mission_file = os.path.join(ROOT, "config", "missions", "default.yaml")
    mission = load_mission(mission_file)
    settings, _ = settings_from_yaml(os.path.join(ROOT, "config", "terrain.yaml"))
    settings.threats_file = os.path.join(ROOT, settings.threats_file)
    terrain = build_terrain(settings)
    layers = load_or_compute(terrain, load_threats(settings.threats_file, terrain), settings.layer_params(),
                             str(tmp_path / "cache"))
    formation = load_formation(os.path.join(ROOT, "config", "formation.yaml"), mission.formation)
    planner_settings, vehicle, _ = load_planner_yaml(os.path.join(ROOT, "config", "planner.yaml"), formation)
    plan, _ = route_mission(mission, Surface.from_layers(layers), terrain.grid, planner_settings, vehicle, formation)
    assert len(plan.routes) <= len(mission.subswarm_uavs)
    assert sorted(t for r in plan.routes for t in r.target_ids) == list(range(len(mission.targets)))

    routes, sizes, fly_over = swarm_routes(plan, mission.depot)
    setup = build_swarm(formation, routes, (terrain.elevation, terrain.grid), sizes, fly_over)
    result = run_batch(setup, 3600.0)
    ticks, position, _, alive, _ = result.track.arrays()

    accounting = Accounting([(r.subswarm_id, [(t, *mission.targets[t]) for t in r.target_ids]) for r in plan.routes],
                            mission.target_radius_m)
    for i, tick in enumerate(ticks):
        for uav in np.flatnonzero(alive[i]):
            accounting.observe(int(uav), int(setup.subswarm[uav]), int(tick), 0, position[i, uav, 0],
                               position[i, uav, 1], 0)
    for uav, state in enumerate(result.states):
        accounting.observe(uav, int(setup.subswarm[uav]), int(ticks[-1]) + 1, 0, state[m.X], state[m.Y],
                           MODE_FINISHED if state[m.STATUS] == m.STATUS_FINISHED else 0)
    outcome = accounting.result(formation.simTimeInterval)
    missed = [t for t in outcome["targets"] if not t["reached"]]
    assert not missed, missed
    assert outcome["uavs_home"] == outcome["uavs_total"] == sum(mission.subswarm_uavs)
