"""The planner's parameters (config.py): one table from the dataclasses, the vehicle from the
formation the mission flies, the settings hash that keys the routers' caches."""
import math

import pytest

from path_planner.config import PARAMETERS, load_planner_yaml, planner_config, settings_hash
from path_planner.problem import PlannerSettings, PlanningError, VehicleModel
from uav_agent.formation import Formation


def test_the_defaults_are_the_dataclasses_and_the_formations():
    settings, vehicle, weights = planner_config({})
    assert settings == PlannerSettings()
    assert vehicle == VehicleModel() == VehicleModel.of_formation(Formation())
    assert PARAMETERS["uavSpeed"][0] == Formation.uavSpeed and PARAMETERS["maxBank"][0] == Formation.maxBank


def test_the_vehicle_is_the_mission_formations(tmp_path):
    (tmp_path / "planner.yaml").write_text("/**:\n  ros__parameters:\n    population: 20\n")
    fast = Formation(uavSpeed=36.0, maxSpeed=40.0, maxBank=30.0)
    settings, vehicle, _ = load_planner_yaml(str(tmp_path / "planner.yaml"), fast)
    assert settings.population == 20 and vehicle.speed == 36.0
    assert vehicle.turn_radius == pytest.approx(36.0 ** 2 / (9.80665 * math.tan(math.radians(30.0))))
    # another airframe is another planner: the routers' triplet caches tell them apart
    assert settings_hash(settings, vehicle) != settings_hash(settings, VehicleModel())


def test_an_unknown_parameter_is_named():
    with pytest.raises(PlanningError, match="unknown planner parameter.*vehicle_speed"):
        planner_config({"vehicle_speed": 25.0})
