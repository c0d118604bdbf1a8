"""One draw flown by the batch engine with the router's own code, as a row of the study's
table. What runs on a worker: no ROS, no Dask."""
import json
import time
from collections import Counter
from dataclasses import replace

import numba

from router.mission import load_mission
from router.retask import DROP_CAPACITY

from ..adaptive import fly
from .draws import drawn_doc

ROW_FIELDS = ("draw_id", "study", "mission", "policy", "point", "draw", "seed", "lose_subswarm", "lose_at_s",
              "value_served", "value_total", "success", "targets", "targets_reached", "dropped_capacity",
              "dropped", "uavs", "uavs_home", "uavs_lost", "lost_by_cause", "flight_s", "revisions", "wall_s")


def fly_draw(inputs, doc: dict, mission_label: str, draw, spec, policy: str, meta: dict) -> dict:
    """Draw `draw` of the mission (its document `doc` at a sweep point; `inputs` its terrain,
    formation, planner and take-off plan, made once; spec: the study's DrawSpec) flown by
    `policy`: the row."""
    t0 = time.perf_counter()
    # a worker is one core: the cluster spreads the draws, so a draw steps its UAVs on one
    # thread (the batch engine's prange would otherwise take every core, for each worker)
    numba.set_num_threads(1)
    mission = load_mission(mission_label, inputs.layers.grid, doc=drawn_doc(doc, draw, spec, policy))
    # the weights the take-off plan was made with (router.choose may have scaled them)
    mission = replace(mission, weights=inputs.mission.weights, router=inputs.mission.router)
    flight = fly(replace(inputs, mission=mission), policy)
    dropped = Counter(e["reason"] for e in flight.targets.values() if not e["served"])
    reached = sum(1 for e in flight.targets.values() if e["served"])
    lost = sum(flight.lost.values())
    return dict(meta, draw=draw.k, seed=draw.seed, lose_subswarm=draw.lose_subswarm, lose_at_s=draw.lose_at_s,
                value_served=flight.value_served, value_total=flight.value_total,
                success=reached == len(flight.targets), targets=len(flight.targets),
                targets_reached=reached, dropped_capacity=dropped.get(DROP_CAPACITY, 0),
                dropped=json.dumps(dict(sorted(dropped.items()))), uavs=flight.uavs, uavs_home=flight.uavs_home,
                uavs_lost=lost, lost_by_cause=json.dumps(dict(sorted(flight.lost.items()))),
                flight_s=flight.flight_s, revisions=len(flight.revisions), wall_s=time.perf_counter() - t0)
