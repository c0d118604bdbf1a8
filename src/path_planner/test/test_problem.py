"""The planning problem (problem.py): the vehicle the formation flies."""
import math

import pytest

from path_planner.problem import VehicleModel


def test_vehicle_model_derives_the_minimum_leg_from_turn_radius():
    v = VehicleModel(speed=25.0, max_bank=math.radians(40.0), turn_limit=math.radians(45.0))
    assert v.turn_radius == pytest.approx(25.0 ** 2 / (9.80665 * math.tan(math.radians(40.0))))
    assert v.min_leg == pytest.approx(2 * v.turn_radius * math.tan(math.radians(22.5)))


def test_the_vehicle_is_the_formations_airframe():
    from uav_agent.airframe import turn_radius
    from uav_agent.formation import Formation
    f = Formation(uavSpeed=25.0, minSpeed=20.0)
    v = VehicleModel.of_formation(f)
    assert (v.speed, v.max_bank, v.turn_limit) == (25.0, math.radians(f.maxBank), math.radians(45.0))
    assert v.turn_radius == turn_radius(25.0, math.radians(f.maxBank))
