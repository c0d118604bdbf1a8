"""The joints of a route, where one triplet's path hands over to the next (thesis 4.2.5:
the first triplet whole, then each later one from its mid): each triplet's path keeps the
turn limit, but the heading change where two of them join is nobody's. Here every joint is
checked in the planner's own cells and, where it turns too sharply, repaired by the
planner's repair (thesis appendix A: the octagon hull), keeping the target at the joint.
ROS-free."""
import math
from dataclasses import dataclass

import numpy as np

from path_planner.evaluate import first_violation
from path_planner.repair import BASE_REPAIR_ROUNDS, new_work, repair_path

ROOM_OCTAGONS = 1.5  # waypoints nearer a sharp joint than this many octagon widths make way
CAPACITY = 64       # waypoints a repaired window may grow to


class JointError(ValueError):
    """A joint the repair cannot make flyable (the message names it)."""


@dataclass(frozen=True)
class JointRule:
    grid: object                # terrain_server.grid.Grid of the planners' layers
    turn_limit: float           # rad
    min_leg_m: float            # metres

    @property
    def min_leg_cells(self):
        return self.min_leg_m / self.grid.cell_size


def _cells(rule, waypoints):
    rows, cols = rule.grid.cell_of([p[0] for p in waypoints], [p[1] for p in waypoints])
    return np.stack([rows, cols], axis=1).astype(np.int64)


def route_joints(where):
    """The joints of a route from its targets' waypoint indices (triplets.route_waypoints): the
    first target lies inside the first triplet's path, every later one ends one part and
    starts the next."""
    return list(where[1:])


def joint_violations(rule, waypoints, joints):
    """The joints (waypoint indices) whose turn breaks the limit, checked in cells."""
    cells = _cells(rule, waypoints)
    return [j for j in joints if _turns_too_sharply(rule, cells, j)]


def _turns_too_sharply(rule, cells, j):
    lo, hi = max(0, j - 1), min(len(cells), j + 2)
    window = np.ascontiguousarray(cells[lo:hi])
    v = first_violation(window, len(window), rule.turn_limit, 0.0, rule.grid.rows, rule.grid.cols)
    return v >= 0 and lo + v == j


def repair_joints(rule, waypoints, where, joints):
    """(waypoints, where, repaired): the route with every sharp joint repaired. waypoints:
    [(x, y, z)], where: index of each target among them, joints: the indices of the joints
    (targets where two triplet paths meet: route_joints). The waypoints closer to a sharp
    joint than the repair octagon needs are dropped, then the planner's repair turns the
    path round through the joint between the waypoints that remain. Raises JointError
    naming a joint it cannot repair."""
    waypoints, where, joints = list(waypoints), list(where), sorted(joints)
    repaired = 0
    scale = max(1, int(math.ceil(rule.min_leg_cells - 1e-9)))
    room = ROOM_OCTAGONS * 3 * scale           # cells: the octagon is 3 x scale wide
    for k in range(len(joints)):
        j = joints[k]
        cells = _cells(rule, waypoints)
        if not _turns_too_sharply(rule, cells, j):
            continue
        before = max([0] + [t for t in where if t < j])
        after = min([len(waypoints) - 1] + [t for t in where if t > j])
        a, b = j - 1, j + 1
        while a > before and math.dist(cells[a], cells[j]) < room:
            a -= 1
        while b < after and math.dist(cells[b], cells[j]) < room:
            b += 1
        keep = sorted({max(before, a - 1), a, j, b, min(after, b + 1)})
        pts = np.zeros((CAPACITY, 2), np.int64)
        pts[:len(keep)] = cells[keep]
        n, mid = repair_path(pts, len(keep), keep.index(j), rule.turn_limit, rule.min_leg_cells, rule.grid.rows,
                             rule.grid.cols, scale, np.zeros((CAPACITY, 2), np.int64), new_work(),
                             BASE_REPAIR_ROUNDS, True)
        if n < 0:
            raise JointError(f"the joint at waypoint {j} ({waypoints[j][0]:.0f}, {waypoints[j][1]:.0f}) turns "
                             f"more than {math.degrees(rule.turn_limit):.0f} deg and cannot be repaired")
        # the window's ends and the target keep their exact positions; new points are cell
        # centres at the height interpolated between the window's ends
        lo, hi = keep[0], keep[-1]
        z0, z1 = waypoints[lo][2], waypoints[hi][2]
        new = []
        for i in range(n):
            if i in (0, mid, n - 1):
                new.append(waypoints[lo if i == 0 else (j if i == mid else hi)])
                continue
            x, y = rule.grid.centre_of(pts[i, 0], pts[i, 1])
            new.append((float(x), float(y), z0 + (z1 - z0) * i / (n - 1)))
        grow = n - (hi - lo + 1)
        waypoints[lo:hi + 1] = new
        where = [t if t <= lo else (lo + mid if t == j else t + grow) for t in where]
        joints = [t if t <= j else t + grow for t in joints]
        repaired += 1
    return waypoints, where, repaired
