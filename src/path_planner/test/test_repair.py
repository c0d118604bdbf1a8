"""The repair of sharp turns (repair.py): the appendix A turn at the mid, a full reversal, a hairpin."""
import math

import numpy as np
from turns import LIMIT, turns

from path_planner.repair import new_work, repair_path


def test_sharp_turn_at_the_mid_is_repaired_into_legal_steps():
    # appendix A: a 150 degree turn at the mid becomes a series of turns of at most 45
    pts = np.zeros((32, 2), np.int64)
    pts[:3] = [(30, 5), (30, 25), (30 + 10, 25 - round(20 * math.cos(math.radians(30))))]
    assert turns(pts[:3])[0] > 140
    start, end = tuple(pts[0]), tuple(pts[2])
    n, mid = repair_path(pts, 3, 1, LIMIT, 1.0, 60, 60, 1, np.zeros_like(pts), new_work())
    assert n > 3
    assert tuple(pts[mid]) == (30, 25)                       # the mid is still visited
    assert max(turns(pts[:n])) <= 45 + 1e-9
    assert tuple(pts[0]) == start and tuple(pts[n - 1]) == end


def test_a_full_reversal_and_a_hairpin_next_to_the_mid_are_repaired():
    # end straight back past the start (P on the segment M..N), and an end 3 cells from the mid
    for triplet in ([(65, 54), (74, 54), (50, 54)], [(107, 12), (62, 48), (65, 45)]):
        pts = np.zeros((40, 2), np.int64)
        pts[:3] = triplet
        n, mid = repair_path(pts, 3, 1, LIMIT, 0.1, 120, 120, 1, np.zeros_like(pts), new_work(), 16, True)
        assert n > 3, triplet
        assert tuple(pts[mid]) == triplet[1] and tuple(pts[0]) == triplet[0] and tuple(pts[n - 1]) == triplet[2]
        assert max(turns(pts[:n])) <= 45 + 1e-9
