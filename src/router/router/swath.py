"""What a path costs when a sub-swarm's formation flies it, not one vehicle (issue 30 item 1;
no ROS). The formation's centre flies the path as its reference (uav_agent.reference, the
rule every agent flies: its turn radius and curvature rate from the formation's width and
speed envelope, corners rounded, targets overflown); its designed slots sit around that
centre at every tick; each slot's track is measured by the flown rule (router.flown: every
cell entered), and the swath's measures are the mean over its slots, as a flown sub-swarm is
measured. So a plan's figures and the router's triplet costs count the cells under the
formation, the formation's turns and the metres its centre flies."""
import hashlib
import math
from dataclasses import dataclass

import numpy as np

from path_planner.evaluate import cost_risk
from uav_agent import model as m
from uav_agent.formation import Formation, layout
from uav_agent.reference import sub_swarm_reference, turn_radius_m
from uav_agent.swarm import clean_route, subswarm_body

from .flown import track_measures
from .mission import MissionError

SWATH_SLOTS = 24      # a formation is measured on at most this many of its slots (spread evenly)


def slot_tracks(table, first, end, fore, lane):
    """(T, k, 2) the designed slots' map positions at ticks [first, end) of a reference."""
    ref = table[first:end]
    ch, sh = np.cos(ref[:, m.R_HEADING])[:, None], np.sin(ref[:, m.R_HEADING])[:, None]
    x, y = m.slot_xy(ref[:, m.R_X, None], ref[:, m.R_Y, None], ch, sh, fore[None, :], lane[None, :])
    return np.stack([x, y], axis=-1)


def swath_measures(surface, table, first, end, fore, lane) -> np.ndarray:
    """(5,) the mean over the slots of each slot's track measures (router.flown's rule)
    flown by the reference `table` over ticks [first, end)."""
    stride = max(1, len(fore) // SWATH_SLOTS)
    xy = slot_tracks(table, first, max(end, first + 2), fore[::stride], lane[::stride])
    return track_measures(xy, np.ones(xy.shape[:2], dtype=bool), surface).mean(axis=0)


@dataclass
class FormationVehicle:
    """The vehicle a triplet is costed for: a sub-swarm's rigid formation (its designed
    slots) flying at `cruise` m/s with the formation's rules (config/formation.yaml)."""
    formation: Formation
    body: np.ndarray          # (k, 3) designed slot offsets of the sub-swarm, m
    cruise: float

    @classmethod
    def for_mission(cls, formation: Formation, sizes):
        """The mission's largest sub-swarm (the widest, with the largest turn radius): one
        triplet cache serves every sub-swarm, so it is costed for the one that turns widest."""
        sizes = [int(s) for s in sizes]
        if not sizes or max(sizes) < 1:
            raise MissionError(f"sub-swarm sizes {sizes}: no sub-swarm to describe a formation for")
        if not formation.slot_rules:
            raise MissionError("formation-aware triplets need rules: slot (the thesis rules have no reference "
                             "to fly)")
        lay = layout(formation, sizes)
        largest = int(np.argmax(sizes))
        return cls(formation, subswarm_body(lay, largest), float(formation.uavSpeed))

    def turn_radius_m(self) -> float:
        return turn_radius_m(self.formation, self.body, self.cruise)

    def describe(self) -> dict:
        """What determines its costs (the triplet cache's key includes it)."""
        f = self.formation
        slots = hashlib.sha256(np.round(self.body, 3).tobytes()).hexdigest()[:16]
        return dict(slots=slots, uavs=len(self.body), cruise=self.cruise, turn_radius_m=round(self.turn_radius_m(), 3),
                    fly_over_angle=f.flyOverAngle, wind=(f.windEast, f.windNorth), dt=f.simTimeInterval,
                    max_accel=f.maxAccel, max_bank=f.maxBank)

    def fly(self, xy, over, from_depot):
        """(table, end tick, fore, lane) of the formation flying the waypoints xy (k, 2) with
        the fly-over flags `over`: from behind the first point as a take-off does
        (from_depot), else from the first point along the first leg."""
        xy = np.asarray(xy, dtype=float)
        heading = None if from_depot else math.atan2(xy[1, 1] - xy[0, 1], xy[1, 0] - xy[0, 0])
        return sub_swarm_reference(self.formation, xy, np.asarray(over, dtype=bool), self.body, self.cruise, heading)


def triplet_costs(vehicle: FormationVehicle, surface, weights, waypoints, mid, from_depot, end_is_target):
    """(full cost, half cost, cost, risk, half risk) of a triplet's path flown by the
    formation: the weighted cost + risk of the whole flight and of its part after the
    formation's centre has passed the mid target (thesis 4.2.5's halves), the cost and risk
    objectives (eq. 3.1, 3.2) of the whole and the risk of the half."""
    over = np.zeros(len(waypoints), dtype=bool)
    over[mid] = True
    over[-1] = bool(end_is_target)
    # repeated points are no legs; a dropped repeat's flag stays on the point it repeats
    xy, over = clean_route([p[:2] for p in waypoints], "triplet path", over)
    mid = int(np.flatnonzero(over)[0])
    table, end, fore, lane = vehicle.fly(xy, over, from_depot)
    passed = np.flatnonzero(table[:end, m.R_WAYPOINT] > mid)
    half_from = int(passed[0]) if len(passed) else end
    w = weights.as_array()
    cost, risk = cost_risk(swath_measures(surface, table, 0, end, fore, lane), w)
    half_cost, half_risk = cost_risk(swath_measures(surface, table, half_from, end, fore, lane), w)
    return cost + risk, half_cost + half_risk, cost, risk, half_risk


def triplet_vehicle(mission, formation):
    """The FormationVehicle a mission's triplets are costed for (None: one vehicle, the
    planner's own costs, where the mission's router says `triplets: single_vehicle`)."""
    if mission.router.triplets == "single_vehicle":
        return None
    if formation is None:
        raise MissionError(f"mission {mission.name}: router.triplets: formation needs the formation the "
                         "sub-swarms fly (config/formation.yaml)")
    return FormationVehicle.for_mission(formation, mission.subswarm_uavs)


def store_triplet(cache, key, waypoints, mid, planner_costs, front, vehicle, surface, weights):
    """Put a planned triplet (node ids `key`, depot 0) in the cache: with the planner's own
    costs (full, half, cost, risk, half risk) for one vehicle (vehicle None), or as the
    FormationVehicle flies its path; the front stays the planner's (the report draws it)."""
    costs = planner_costs if vehicle is None else triplet_costs(
        vehicle, surface, weights, waypoints, mid, from_depot=key[0] == 0, end_is_target=key[2] != 0)
    cache.put(key, *costs[:2], waypoints, mid, *costs[2:], front)
