"""Conversions between the planner core and swarm_msgs (no rclpy)."""
import dataclasses
import math

import numpy as np
from geometry_msgs.msg import Point

from swarm_msgs.msg import MeasuresOfMerit, ParetoPoint

from .problem import PlannerSettings, PlanningError, Surface, VehicleModel, Weights


def surface_from_response(response) -> Surface:
    g = response.grid
    shape = (g.rows, g.cols)
    layers = {}
    for name in ("elevation", "detect", "kill", "terrain"):
        data = np.asarray(getattr(response, name), dtype=np.float64)
        if data.size != g.rows * g.cols:
            raise PlanningError(f"GetTerrain: layer '{name}' has {data.size} values, expected {g.rows} x {g.cols}")
        layers[name] = data.reshape(shape)
    return Surface(cell_size=g.cell_size, clearance=response.clearance, content_hash=response.content_hash,
                   origin_x=g.origin_x, origin_y=g.origin_y, **layers)


def measures_msg(m):
    return MeasuresOfMerit(path=float(m[0]), climb=float(m[1]), detect=float(m[2]), kill=float(m[3]),
                           terrain=float(m[4]))


def points_msg(surface, cells, xy):
    return [Point(x=float(x), y=float(y), z=float(surface.elevation[r, c] + surface.clearance))
            for (r, c), (x, y) in zip(cells, xy)]


def goal_problem(goal, defaults_weights: Weights, vehicle: VehicleModel, settings: PlannerSettings):
    """Weights, vehicle and settings for a goal: zero fields take the planner's defaults."""
    raw = (goal.alpha, goal.beta, goal.delta, goal.lambda_kill, goal.omega)
    if any(not math.isfinite(v) for v in raw):
        raise PlanningError(f"weights: must be finite, got {raw}")
    weights = Weights(*raw) if any(raw) else defaults_weights
    if not math.isfinite(goal.turn_limit) or goal.turn_limit < 0:
        raise PlanningError(f"turn_limit: must be >= 0 rad (0 = default), got {goal.turn_limit}")
    if goal.turn_limit > 0:
        vehicle = VehicleModel(vehicle.speed, vehicle.max_bank, goal.turn_limit)
    s = dataclasses.replace(settings)
    if goal.population:
        s.population = int(goal.population)
    if goal.generations:
        s.generations = int(goal.generations)
    if goal.selection_rule:
        s.selection_rule = goal.selection_rule
    s.validate()
    weights.validate()
    vehicle.validate()
    return weights, vehicle, s


def fill_result(result, surface, triplet, name, with_pareto=True):
    """A PlanTriplet result (or, without the name, a TripletSolution) from a TripletResult."""
    chosen = triplet.chosen
    result.success = True
    result.waypoints = points_msg(surface, chosen.cells, chosen.waypoints)
    result.mid_index = chosen.mid_index
    result.full_cost = triplet.full_cost
    result.half_cost = triplet.half_cost
    result.half_risk = triplet.half_risk
    result.cost = chosen.cost
    result.risk = chosen.risk
    result.measures = measures_msg(chosen.measures)
    result.half_measures = measures_msg(triplet.half_measures)
    result.pareto_cost = [float(p.cost) for p in triplet.pareto]
    result.pareto_risk = [float(p.risk) for p in triplet.pareto]
    if with_pareto:
        result.pareto = [ParetoPoint(cost=p.cost, risk=p.risk, measures=measures_msg(p.measures),
                                     waypoints=points_msg(surface, p.cells, p.waypoints)) for p in triplet.pareto]
    result.solve_time_s = triplet.solve_time_s
    if name is not None:
        result.planner_name = name
    return result
