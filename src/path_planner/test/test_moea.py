"""The MOEA's operators (moea.py) one by one, against hand-worked cases and the feasibility
rule (evaluate.first_violation), not through plan_triplet."""
import math

import numpy as np
import pytest
from numba import njit

from path_planner import moea
from path_planner.evaluate import first_violation, heading, turn_angle
from path_planner.repair import new_work

LIMIT = math.radians(45.0)
ROWS = COLS = 60
CAP = 64


@njit
def _seed(value):
    np.random.seed(value)          # numba's generator, the one the kernels draw from


def path(*cells):
    pts = np.zeros((CAP, 2), np.int64)
    pts[:len(cells)] = cells
    return pts


def feasible(pts, n, min_leg=1.0):
    return first_violation(pts, n, LIMIT, min_leg, ROWS, COLS) < 0


def test_the_rank_counts_the_members_that_dominate_each_one():
    # (1, 5) and its copy dominate neither each other nor (2, 2); (2, 2) dominates (3, 3) and (4, 6);
    # (1, 5) dominates (4, 6) too
    obj = np.array([[1.0, 5.0], [2.0, 2.0], [3.0, 3.0], [1.0, 5.0], [4.0, 6.0]])
    assert moea.dominance_rank(obj, 5).tolist() == [0, 0, 1, 0, 4]
    assert moea.dominance_rank(obj, 2).tolist() == [0, 0]        # only the first `count` members


def test_the_archive_keeps_only_the_non_dominated_and_no_duplicates():
    AP = np.zeros((3, CAP, 2), np.int64)
    AN, AM = np.zeros(3, np.int64), np.zeros(3, np.int64)
    AMEAS, AOBJ = np.zeros((3, 5)), np.zeros((3, 2))
    count = np.zeros(1, np.int64)
    pts = path((0, 0), (5, 5), (9, 9))

    def add(cost, risk):
        moea.archive_add(AP, AN, AM, AMEAS, AOBJ, count, pts, 3, 1, np.full(5, cost), np.array([cost, risk]))
        return sorted(map(tuple, AOBJ[:count[0]].tolist()))
    assert add(3, 3) == [(3, 3)]
    assert add(2, 4) == [(2, 4), (3, 3)]              # a trade-off: both kept
    assert add(3, 3) == [(2, 4), (3, 3)]              # equal to an archived one: refused
    assert add(4, 4) == [(2, 4), (3, 3)]              # dominated: refused
    assert add(1, 6) == [(1, 6), (2, 4), (3, 3)]
    assert add(0.5, 7) == [(1, 6), (2, 4), (3, 3)]    # full: a new trade-off is not taken
    assert add(1, 1) == [(1, 1)]                      # dominates all: they go
    assert AN[0] == 3 and AM[0] == 1 and AMEAS[0, 0] == 1.0


def test_midpoint_crossover_joins_a_first_half_and_b_second_half():
    a = path((10, 10), (10, 20), (10, 30), (10, 40), (10, 50))      # mid at index 2
    b = path((10, 10), (20, 30), (10, 30), (20, 40), (20, 50))      # mid at index 2
    child = np.zeros((CAP, 2), np.int64)
    n, mid = moea.crossover(a, 2, b, 5, 2, child, LIMIT, 1.0, ROWS, COLS, 1, np.zeros((CAP, 2), np.int64), new_work())
    assert mid == 2 and tuple(child[mid]) == (10, 30)
    assert [tuple(p) for p in child[:3]] == [(10, 10), (10, 20), (10, 30)]       # a's start to mid as they were
    assert tuple(child[n - 1]) == (20, 50) and feasible(child, n)                 # b's end, made flyable


def test_a_crossover_too_long_for_the_chromosome_is_refused():
    a = path(*[(5, c) for c in range(0, 60, 2)])         # 30 points, mid at 29
    b = path(*[(6, c) for c in range(0, 60, 1)])         # 60 points, mid at 0
    child = np.zeros((CAP, 2), np.int64)
    assert moea.crossover(a, 29, b, 60, 0, child, LIMIT, 1.0, ROWS, COLS, 1, np.zeros((CAP, 2), np.int64),
                          new_work()) == (-1, -1)


@pytest.mark.parametrize("op", [moea.OP_ADD, moea.OP_DELETE, moea.OP_ALTER])
def test_every_mutation_keeps_start_mid_and_end_and_yields_a_feasible_path_or_nothing(op):
    _seed(4)
    changed = 0
    for _ in range(200):
        pts = path((30, 2), (28, 15), (30, 30), (32, 45), (30, 57))
        before = pts.copy()
        n, mid = moea.mutate(pts, 5, 2, op, 3, 3, LIMIT, 1.0, ROWS, COLS, 1, np.zeros((CAP, 2), np.int64),
                             np.zeros((CAP, 2), np.int64), new_work())
        if n < 0:
            assert np.array_equal(pts, before), "a failed mutation changed the member"
            continue
        changed += 1
        assert tuple(pts[0]) == (30, 2) and tuple(pts[mid]) == (30, 30) and tuple(pts[n - 1]) == (30, 57)
        assert feasible(pts, n)
        if op == moea.OP_DELETE:
            assert n <= 4 or not np.array_equal(pts[:5], before[:5])
    assert changed > 50                                  # most mutations of this easy path succeed


def test_a_mutation_never_moves_the_mid_of_a_three_point_path():
    pts = path((30, 2), (30, 30), (30, 57))
    for op in (moea.OP_DELETE, moea.OP_ALTER):
        assert moea.mutate(pts, 3, 1, op, 3, 3, LIMIT, 1.0, ROWS, COLS, 1, np.zeros((CAP, 2), np.int64),
                           np.zeros((CAP, 2), np.int64), new_work()) == (-1, -1)


def test_segment_replace_keeps_the_triplet_and_stays_feasible():
    _seed(9)
    replaced = 0
    for _ in range(100):
        pts = path((30, 2), (30, 15), (30, 30), (30, 45), (30, 57))
        n, mid = moea.segment_replace(pts, 5, 2, 3, LIMIT, 1.0, ROWS, COLS, 1, np.zeros((CAP, 2), np.int64),
                                      np.zeros((CAP, 2), np.int64), new_work())
        if n < 0:
            continue
        replaced += 1
        assert tuple(pts[0]) == (30, 2) and tuple(pts[mid]) == (30, 30) and tuple(pts[n - 1]) == (30, 57)
        assert feasible(pts, n)
    assert replaced > 20


def test_the_triplet_base_flies_a_sharp_mid_turn_within_the_limit():
    base = np.zeros((CAP, 2), np.int64)
    start, mid, end = np.array([30, 5]), np.array([30, 30]), np.array([38, 18])      # a ~150 degree turn at the mid
    n, m = moea.triplet_base(base, start, mid, end, LIMIT, 1.0, ROWS, COLS, 1, np.zeros((CAP, 2), np.int64), new_work())
    assert n > 3 and tuple(base[0]) == (30, 5) and tuple(base[m]) == (30, 30) and tuple(base[n - 1]) == (38, 18)
    assert feasible(base, n)
    legs = [heading(*base[i], *base[i + 1]) for i in range(n - 1)]
    turns = [turn_angle(a, b) for a, b in zip(legs, legs[1:])]
    assert max(turns) <= LIMIT + 1e-9
