"""The in-flight deciders' test world (test_inflight, test_consensus_flight): a flat map of
160 x 160 cells of 100 m, three targets north of the depot, two sub-swarms of 6 and 4 UAVs
flying to the first two, and the planner core on the flat terrain."""
import numpy as np

from path_planner.problem import PlannerSettings, Surface, VehicleModel, Weights
from router.replan import TripletPaths
from terrain_server.grid import Grid
from uav_agent.formation import Formation
from uav_agent.swarm import build_swarm

GRID = Grid(160, 160, 100.0, -5000.0, -5000.0)
DEPOT = (0.0, 0.0)
TARGETS = np.array([[0.0, 3000.0], [3000.0, 3000.0], [-2500.0, 4000.0]])
ROUTES = [np.array([DEPOT, (0.0, 3000.0), (0.0, 6000.0), DEPOT]), np.array([DEPOT, (3000.0, 3000.0), DEPOT])]


def two_subswarms():
    return build_swarm(Formation(NumInitUavs=10), ROUTES, sizes=[6, 4])


def flat_paths():
    flat = Surface(*(np.zeros((GRID.rows, GRID.cols)) for _ in range(4)), cell_size=GRID.cell_size,
                   origin_x=GRID.origin_x, origin_y=GRID.origin_y)
    return TripletPaths.in_process(flat, Weights(), VehicleModel(), PlannerSettings(population=12, generations=8), 3)
