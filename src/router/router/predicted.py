"""What a plan predicts of each route and what its sub-swarm flew, each by one rule (no ROS):
the thesis' five measures of merit (path length, climb, detect, kill, hideability), the
weighted cost + risk, and the duration.

- predicted: the route as its sub-swarm's formation flies it (router.swath: the reference
  every agent flies, its designed slots around it, each slot's track measured by the flown
  rule, the mean over the slots), and the seconds that reference takes to fly the route home
  (replan.route_reference: the formation's own kinematics). With rule="polyline" the
  measures are those of the waypoint polyline as the single-vehicle planner evaluates a path
  (path_planner.evaluate.path_measures), the prediction before issue 30;
- flown: per sub-swarm the mean of its UAVs' track measures (router.flown, the benchmarks'
  rule), and the seconds until its last UAV stopped flying (home, or lost).
"""
import math

import numpy as np

from path_planner.evaluate import surface_measures

from .flown import track_measures
from .swath import swath_measures

MEASURES = ("length_m", "climb", "detect", "kill", "hideability")
FIELDS = MEASURES + ("cost", "duration_s")


def _figures(measures, weights, duration_s) -> dict:
    out = {name: float(v) for name, v in zip(MEASURES, measures)}
    out["cost"] = float(np.dot(measures, weights.as_array()))
    out["duration_s"] = float(duration_s)
    return out


def polyline_measures(surface, xy) -> np.ndarray:
    """(5,) the planner's measures of the polyline through the map points xy (k, 2)."""
    cells = [surface.cell_of(float(x), float(y)) for x, y in xy]
    cells = [c for i, c in enumerate(cells) if i == 0 or c != cells[i - 1]]
    return surface_measures(surface, cells) if len(cells) > 1 else np.zeros(5)


RULES = ("formation", "polyline")


def predicted(surface, weights, setup, routes, fly_over, depot, rule="formation") -> dict:
    """sub-swarm -> FIELDS of each route of a flown SwarmSetup (the plan's routes, waypoints
    (k, 2) and fly-over flags per sub-swarm, as uav_agent.ros_io.routes_from_plan gives them),
    measured by `rule` (one of RULES)."""
    from .replan import Fleet, route_reference
    if rule not in RULES:
        raise ValueError(f"prediction rule {rule!r}: expected one of {RULES}")
    out = {}
    for s, (xy, over) in enumerate(zip(routes, fly_over)):
        cruise = setup.timing.cruise[s] if setup.timing is not None else setup.formation.uavSpeed
        fleet = Fleet(s, (depot[0], depot[1], math.nan), 0, math.inf, cruise)
        table, end, fore, lane = route_reference(setup, fleet, xy, over)
        measures = (swath_measures(surface, table, 0, end, fore, lane) if rule == "formation"
                    else polyline_measures(surface, np.asarray(xy, dtype=float)))
        out[s] = _figures(measures, weights, end * setup.formation.simTimeInterval)
    return out


def flown(surface, weights, ticks, xy, alive, subswarm, step_s) -> dict:
    """sub-swarm -> FIELDS flown: ticks (T,), xy (T, n, >= 2) and alive (T, n) the recorded
    tracks (a UAV flying at a tick), subswarm (n,) each UAV's sub-swarm."""
    per_uav = track_measures(xy, alive, surface)
    out = {}
    for s in np.unique(subswarm):
        members = subswarm == s
        flying = alive[:, members].any(axis=1)
        last = int(ticks[np.flatnonzero(flying)[-1]]) + 1 if flying.any() else 0
        out[int(s)] = _figures(per_uav[members].mean(axis=0), weights, last * step_s)
    return out


def against_flown(routes, surface, weights, ticks, xy, alive, subswarm, step_s) -> dict:
    """sub-swarm -> dict(predicted, flown, error_pct) of a plan's routes (swarm_msgs Route, with
    their predicted figures) and the recorded tracks (flown's arguments): what the report
    shows, from the two rules above."""
    flew = flown(surface, weights, ticks, xy, alive, subswarm, step_s)
    out = {}
    for route in routes:
        s = int(route.subswarm_id)
        if s not in flew:
            continue
        m = route.predicted
        plan = dict(zip(MEASURES, (m.path, m.climb, m.detect, m.kill, m.terrain)), cost=route.predicted_cost,
                    duration_s=route.predicted_duration_s)
        out[s] = dict(predicted=plan, flown=flew[s], error_pct=errors(plan, flew[s]))
    return out


def errors(predicted_figures, flown_figures) -> dict:
    """field -> (flown - predicted) / predicted in percent (None where nothing was predicted)."""
    return {k: (100.0 * (flown_figures[k] - predicted_figures[k]) / predicted_figures[k]
                if predicted_figures[k] else None) for k in FIELDS}
