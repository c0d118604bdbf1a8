"""The fixed wing's turn in a coordinated turn, the one home of gravity and of the
turn-rate and turn-radius rule for the model (model.py, formation.py, reference.py) and the
planner's vehicle (path_planner.problem.VehicleModel, derived from the formation). ROS-free."""
import math

GRAVITY = 9.80665     # m/s^2


def turn_rate(speed: float, bank: float) -> float:
    """rad/s of a coordinated turn at airspeed `speed` (m/s) and bank angle `bank` (rad)."""
    return GRAVITY * math.tan(bank) / speed


def turn_radius(speed: float, bank: float) -> float:
    """Metres: the radius of that turn, speed / turn rate."""
    return speed * speed / (GRAVITY * math.tan(bank))
