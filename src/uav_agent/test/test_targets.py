"""The reached rule (uav_agent/targets.py): horizontal, inclusive at the radius."""
import numpy as np

from uav_agent.targets import TARGET_RADIUS_M, horizontal_miss, reached


def test_a_pass_at_the_radius_reaches_and_one_beyond_does_not():
    assert reached(float(horizontal_miss(90.0, 120.0, 0.0, 0.0)))               # 150 m exactly
    assert not reached(float(horizontal_miss(90.0, 120.1, 0.0, 0.0)))
    assert reached(400.0, radius_m=500.0) and not reached(TARGET_RADIUS_M + 1e-9)


def test_the_miss_is_horizontal_and_takes_arrays():
    x, y = np.array([0.0, 3.0, 300.0]), np.array([0.0, 4.0, 0.0])
    assert horizontal_miss(x, y, 0.0, 0.0).tolist() == [0.0, 5.0, 300.0]
    assert reached(horizontal_miss(x, y, 0.0, 0.0)).tolist() == [True, True, False]
