"""System test: the swarm flown through the ROS graph (sim clock, two agent hosts and the
terrain server as separate processes) equals the batch engine, step by step, in both clock
schedules; no agent ever holds more than 13 state subscriptions."""
import math
import os

import pytest
import yaml

from sim_clock.protocol import FLAG_WAYPOINT_REACHED
from swarm_bringup.swarm_graph import deviation_from_batch, run_swarm_graph
from terrain_server.scenario import build_terrain
from terrain_server.summary import settings_from_yaml
from uav_agent.batch import run_batch
from uav_agent.formation import load_formation
from uav_agent.scenarios import load_routes, thesis_routes
from uav_agent.swarm import build_swarm

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
NUM_UAVS = 36
SIZES = [12, 6, 6, 6, 6]
OVERRIDES = {"NumInitUavs": NUM_UAVS, "swarmHeight": 3,   # three layers: up to 13 neighbours
             "windEast": 4.0, "gustAmplitude": 1.0}     # and the fixed wing in gusty wind
DURATION_S = 75.0
TOLERANCE_M = 1e-6


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("swarm")
    terrain_file = tmp / "terrain.yaml"
    terrain_file.write_text(yaml.safe_dump({"terrain_server": {"ros__parameters": dict(
        terrain_source="synthetic", cell_size=100.0, synthetic_rows=80, synthetic_cols=80,
        synthetic_relief=250.0, synthetic_base=200.0, synthetic_seed=3, threats_file="",
        clearance=60.0, hideability_radius=300.0, layer_cache_dir=str(tmp / "cache"))}}))
    routes = thesis_routes(depot=(4000.0, 800.0), trunk_m=500.0, leg_m=700.0, legs=5,
                           zigzag_deg=45.0)
    routes_file = tmp / "routes.yaml"
    routes_file.write_text(yaml.safe_dump({"routes": [
        {"waypoints": r.tolist(), "num_uavs": n} for r, n in zip(routes, SIZES)]}))
    settings, _ = settings_from_yaml(str(terrain_file))
    terrain = build_terrain(settings)
    formation = load_formation(os.path.join(ROOT, "config", "formation.yaml"),
                               OVERRIDES)
    loaded, sizes = load_routes(str(routes_file))
    setup = build_swarm(formation, loaded, (terrain.elevation, terrain.grid), sizes)
    batch = run_batch(setup, DURATION_S)
    return dict(tmp=tmp, terrain_file=terrain_file, routes_file=routes_file, setup=setup,
                batch=batch)


def test_batch_scenario_has_a_split_turns_and_every_mode(scenario):
    batch, setup = scenario["batch"], scenario["setup"]
    modes = batch.schedule.steps_per_mode
    assert all(modes[k] > 0 for k in modes), modes
    ticks, position, *_ = batch.track.arrays()
    centroids = [position[-1, setup.subswarm == s, :2].mean(axis=0) for s in range(len(SIZES))]
    spread = max(math.dist(centroids[0], c) for c in centroids[1:])
    assert spread > 300.0, "the sub-swarms did not split"
    assert any(flags & FLAG_WAYPOINT_REACHED for events in batch.arrival_ticks.values()
               for _, flags in events)


@pytest.mark.parametrize("schedule", ["lockstep", "warp"])
def test_graph_equals_batch(scenario, schedule):
    run = run_swarm_graph(NUM_UAVS, DURATION_S, str(scenario["routes_file"]),
                          str(scenario["tmp"] / f"logs_{schedule}"), schedule=schedule, hosts=2,
                          overrides=list(OVERRIDES.items()),
                          terrain_params_file=str(scenario["terrain_file"]), timeout_s=240.0)
    batch = scenario["batch"]
    worst, missing = deviation_from_batch(run.positions, batch.track, NUM_UAVS)
    assert not missing, f"{len(missing)} states never seen, first {missing[:5]}"
    assert worst <= TOLERANCE_M, f"graph and batch differ by {worst} m"
    assert 0 < run.max_state_subscriptions <= 13
    assert run.clock_summary["steps_per_mode"] == {
        "warp": batch.schedule.steps_per_mode[0], "sync": batch.schedule.steps_per_mode[1],
        "turn_sync": batch.schedule.steps_per_mode[2]}
    if schedule == "warp":
        assert run.clock_summary["rollbacks"] > 0
