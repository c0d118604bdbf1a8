"""Joints between consecutive triplet paths checked and repaired within the turn limit
(router/joints.py)."""
import numpy as np


def test_a_hairpin_joint_between_two_triplet_paths_is_repaired_within_the_turn_limit():
    import math as _math

    from path_planner.evaluate import first_violation
    from router.joints import JointRule, joint_violations, route_joints
    from router.plan import assemble_plan
    from router.triplets import TripletCache, route_waypoints
    from terrain_server.grid import Grid
    grid = Grid(rows=100, cols=100, cell_size=100.0)
    points = np.array([[5050.0, 2050.0], [5050.0, 5050.0], [5050.0, 8050.0], [6050.0, 5050.0]])
    cache = TripletCache("", {})
    z = 0.0
    cache.put((0, 1, 2), 1.0, 0.5, [(5050, 2050, z), (5050, 5050, z), (5050, 8050, z)], 1, 1.0, 0.0, 0.0)
    # the next triplet left n2 heading south-south-east: 166 degrees from the first's arrival
    cache.put((1, 2, 3), 1.0, 0.5, [(5050, 5050, z), (5050, 8050, z), (5550, 6050, z), (6050, 5050, z)], 1, 1.0,
              0.0, 0.0)
    cache.put((2, 3, 0), 1.0, 0.5, [(5050, 8050, z), (6050, 5050, z), (6050, 3050, z), (5050, 2050, z)], 1, 1.0,
              0.0, 0.0)
    rule = JointRule(grid, _math.radians(45.0), 250.0)
    waypoints, where = route_waypoints([1, 2, 3], cache, points)
    assert joint_violations(rule, waypoints, route_joints(where)) == [where[1]]
    plan = assemble_plan([[1, 2, 3]], cache, points, [10], rule)
    assert (plan.joints, plan.joints_repaired) == (2, 1)
    route = plan.routes[0]
    rows, cols = grid.cell_of([p[0] for p in route.waypoints], [p[1] for p in route.waypoints])
    cells = np.ascontiguousarray(np.stack([rows, cols], axis=1).astype(np.int64))
    assert first_violation(cells, len(cells), rule.turn_limit, rule.min_leg_cells, grid.rows, grid.cols) < 0
    for k, target in route.target_at.items():
        assert route.waypoints[k][:2] == tuple(points[target + 1])      # still over every target
    unrepaired = assemble_plan([[1, 2, 3]], cache, points, [10]).routes[0]
    assert len(route.waypoints) > len(unrepaired.waypoints) and route.length_m > unrepaired.length_m

