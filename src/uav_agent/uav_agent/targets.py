"""When a target counts as reached, the one rule of the project (no ROS): a UAV of the
sub-swarm whose route serves it passes within the mission's target_radius_m of it,
horizontally (the formation's centre lane flies over the target). The recorder's outcome
(swarm_bringup.outcome, state by state), the metrics' closest passes over whole tracks, the
time-on-target capture and the mission loader's default all take it from here."""
import numpy as np

TARGET_RADIUS_M = 150.0     # the default target_radius_m of a mission, metres


def horizontal_miss(x, y, target_x, target_y):
    """Horizontal distance of positions from a target, metres (floats or arrays)."""
    return np.hypot(np.subtract(x, target_x), np.subtract(y, target_y))


def reached(miss_m, radius_m=TARGET_RADIUS_M):
    """Whether a pass this far from the target (horizontally) reaches it."""
    return miss_m <= radius_m
