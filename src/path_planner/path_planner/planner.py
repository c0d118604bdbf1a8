"""Plan one triplet start -> mid -> end with the MOEA (Python driver of moea.py)."""
from dataclasses import dataclass, field
import math
import time

import numpy as np

from . import moea
from .evaluate import cost_risk, first_violation, new_buffers, path_measures
from .problem import PlannerSettings, PlanningError, Surface, VehicleModel, Weights


@dataclass
class ParetoPath:
    cost: float
    risk: float
    measures: np.ndarray       # path, climb, detect, kill, terrain
    cells: np.ndarray          # (n, 2) row, col
    waypoints: np.ndarray      # (n, 2) map metres
    mid_index: int


@dataclass
class TripletResult:
    chosen: ParetoPath
    half_measures: np.ndarray
    full_cost: float           # weighted cost + risk of the whole chosen path
    half_cost: float           # weighted cost + risk from mid to end (thesis 4.2.5)
    pareto: list
    generations: int
    solve_time_s: float
    history: list = field(default_factory=list)   # (generation, best cost, best risk, archive size)

    @property
    def cost(self):
        return self.chosen.cost

    @property
    def risk(self):
        return self.chosen.risk


def _cells(surface, points):
    cells = [surface.cell_of(float(x), float(y)) for x, y in points]
    names = ("start", "mid", "end")
    for i in range(3):
        for j in range(i + 1, 3):
            if cells[i] == cells[j]:
                raise PlanningError(f"{names[i]} and {names[j]} fall in the same cell {cells[i]}; "
                                    "they must be distinct")
    return [np.array(c, dtype=np.int64) for c in cells]


def plan_triplet(surface: Surface, start, mid, end, weights=Weights(), vehicle=VehicleModel(),
                 settings=PlannerSettings(), seed=1, feedback=None, cancelled=None) -> TripletResult:
    """Run the MOEA. `feedback(generation, best_cost, best_risk, archive_size)` is called
    after each generation; `cancelled()` returning True stops it (PlanningError)."""
    settings.validate()
    weights.validate()
    vehicle.validate()
    s, m, e = _cells(surface, (start, mid, end))
    t0 = time.perf_counter()
    rows, cols = surface.rows, surface.cols
    w = weights.as_array()
    limit = float(vehicle.turn_limit)
    min_leg = vehicle.min_leg / surface.cell_size
    scale = max(1, int(math.ceil(min_leg - 1e-9)))
    pop, cap = settings.population, settings.max_points
    P = np.zeros((pop, cap, 2), np.int64)
    Q = np.zeros_like(P)
    N = np.zeros(pop, np.int64)
    M = np.zeros(pop, np.int64)
    QN, QM = np.zeros_like(N), np.zeros_like(M)
    MEAS = np.zeros((pop, 5))
    OBJ = np.zeros((pop, 2))
    acap = settings.archive_size
    AP = np.zeros((acap, cap, 2), np.int64)
    AN = np.zeros(acap, np.int64)
    AM = np.zeros(acap, np.int64)
    AMEAS = np.zeros((acap, 5))
    AOBJ = np.zeros((acap, 2))
    acount = np.zeros(1, np.int64)
    buf_r, buf_c, buf_l = new_buffers(rows, cols)
    tmp = np.zeros((cap, 2), np.int64)
    scratch = np.zeros((cap, 2), np.int64)
    layers = (surface.elevation, surface.detect, surface.kill, surface.terrain, surface.cell_size)
    ok = moea.init_population(P, N, M, MEAS, OBJ, AP, AN, AM, AMEAS, AOBJ, acount, s, m, e,
                              int(seed) % (2 ** 32), *layers, w, limit, min_leg, scale,
                              settings.init_spread, settings.cells_per_init_point,
                              buf_r, buf_c, buf_l, scratch)
    if not ok:
        raise PlanningError("the turn at mid cannot be repaired within the map "
                            "(mid too close to start/end or to the map edge)")
    p_ops = np.array([settings.p_add, settings.p_delete, settings.p_alter])
    quota = np.array(settings.selection_quota, np.int64)
    explore = PlannerSettings.EXPLORE.index(settings.explore)
    history = []
    for g in range(1, settings.generations + 1):
        if cancelled is not None and cancelled():
            raise PlanningError(f"cancelled after {g - 1} generations")
        moea.generation(P, N, M, MEAS, OBJ, Q, QN, QM, AP, AN, AM, AMEAS, AOBJ, acount, s, m, e,
                        *layers, w, limit, min_leg, scale, settings.init_spread,
                        settings.cells_per_init_point, settings.alter_cells, p_ops, quota,
                        explore, settings.explore_rate, buf_r, buf_c, buf_l, tmp, scratch)
        count = int(acount[0])
        best = (float(AOBJ[:count, 0].min()), float(AOBJ[:count, 1].min()), count)
        history.append((g,) + best)
        if feedback is not None:
            feedback(g, *best)

    count = int(acount[0])
    pareto = []
    for a in range(count):
        cells = AP[a, :AN[a]].copy()
        bad = first_violation(cells, len(cells), limit, min_leg, rows, cols)
        if bad >= 0:   # never returned: a rule-breaking path is a planner bug
            raise PlanningError(f"internal error: archived path {a} breaks the rules at waypoint {bad}")
        xy = np.array([surface.centre_of(r, c) for r, c in cells])
        pareto.append(ParetoPath(float(AOBJ[a, 0]), float(AOBJ[a, 1]), AMEAS[a].copy(), cells, xy, int(AM[a])))
    pareto.sort(key=lambda p: p.cost)
    chosen = choose(pareto, settings.selection_rule)
    half = np.zeros(5)
    path_measures(chosen.cells, chosen.mid_index, len(chosen.cells) - 1, *layers[:4], surface.cell_size,
                  buf_r, buf_c, buf_l, half)
    hc, hr = cost_risk(half, w)
    return TripletResult(chosen, half, chosen.cost + chosen.risk, hc + hr, pareto,
                         settings.generations, time.perf_counter() - t0, history)


def choose(pareto, rule):
    """The path handed to the router. min_weighted (default): least cost + risk, i.e. the
    aggregate of all five weighted measures; min_cost / min_risk: an end of the front."""
    if rule == "min_cost":
        return min(pareto, key=lambda p: (p.cost, p.risk))
    if rule == "min_risk":
        return min(pareto, key=lambda p: (p.risk, p.cost))
    return min(pareto, key=lambda p: p.cost + p.risk)
