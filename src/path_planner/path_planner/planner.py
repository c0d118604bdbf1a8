"""Plan one triplet start -> mid -> end with the MOEA (Python driver of moea.py)."""
import math
import time
from dataclasses import dataclass, field

import numpy as np

from . import moea
from .evaluate import cost_risk, first_violation, new_buffers, path_measures
from .guide import coarse_guide
from .problem import PlannerSettings, PlanningError, Surface, VehicleModel, Weights
from .repair import new_work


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
    half_risk: float           # risk objective from mid to end (the router's route risk)
    pareto: list
    generations: int
    solve_time_s: float
    history: list = field(default_factory=list)   # (generation, best cost, best risk, archive size)
    infeasible_dropped: int = 0  # archived paths that broke a rule (a planner bug), left out of pareto

    @property
    def cost(self):
        return self.chosen.cost

    @property
    def risk(self):
        return self.chosen.risk


def _cells(surface, points):
    """The triplet's cells. start == end is an out-and-back (a one-target route: depot,
    target, depot): the repair turns the path round within the turn limit."""
    cells = [surface.cell_of(float(x), float(y)) for x, y in points]
    for name, cell in (("start", cells[0]), ("end", cells[2])):
        if cell == cells[1]:
            raise PlanningError(f"{name} and mid fall in the same cell {cell}; they must be distinct")
    return [np.array(c, dtype=np.int64) for c in cells]


def plan_triplet(surface: Surface, start, mid, end, weights=Weights(), vehicle=VehicleModel(),
                 settings=None, seed=1, feedback=None, cancelled=None) -> TripletResult:
    """Run the MOEA. `feedback(generation, best_cost, best_risk, archive_size)` is called
    after each generation; `cancelled()` returning True stops it (PlanningError)."""
    settings = PlannerSettings() if settings is None else settings
    settings.validate()
    weights.validate()
    vehicle.validate()
    t0 = time.perf_counter()
    s, m, e = _cells(surface, (start, mid, end))
    offset, rows, cols, layers = _search_window(surface, (s, m, e), settings.window_margin)
    s, m, e = s - offset, m - offset, e - offset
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
    work = new_work()
    guides, guide_n, guide_mid = _guides(Surface(*layers[:4], surface.cell_size, surface.clearance), s, m, e,
                                         weights, limit, settings, cap, vehicle.turn_radius / surface.cell_size)
    base = np.zeros((cap, 2), np.int64)
    bn, bm = moea.triplet_base(base, s, m, e, limit, min_leg, rows, cols, scale, scratch, work)
    if bn < 0:
        raise PlanningError("the turn at mid cannot be repaired within the map "
                            "(mid too close to start/end or to the map edge)")
    population = moea.Paths(P, N, M, MEAS, OBJ)
    archive = moea.Archive(AP, AN, AM, AMEAS, AOBJ, acount)
    triplet = moea.Triplet(s, m, e, base, bn, bm)
    window = moea.Layers(*layers)
    model = moea.Vehicle(w, limit, min_leg, scale)
    ops = moea.Operators(settings.init_spread, settings.cells_per_init_point, settings.alter_cells,
                         np.array([settings.p_add, settings.p_delete, settings.p_alter]),
                         np.array(settings.selection_quota, np.int64),
                         PlannerSettings.EXPLORE.index(settings.explore), settings.explore_rate)
    ws = moea.Work(buf_r, buf_c, buf_l, tmp, scratch, work)
    moea.init_population(population, archive, triplet, int(seed) % (2 ** 32), window, model, ops, ws,
                         guides, guide_n, guide_mid)
    history = []
    for g in range(1, settings.generations + 1):
        if cancelled is not None and cancelled():
            raise PlanningError(f"cancelled after {g - 1} generations")
        moea.generation(population, (Q, QN, QM), archive, triplet, window, model, ops, ws)
        count = int(acount[0])
        best = (float(AOBJ[:count, 0].min()), float(AOBJ[:count, 1].min()), count)
        history.append((g,) + best)
        if feedback is not None:
            feedback(g, *best)

    if settings.polish_passes > 0:
        _polish(archive, window, model, ws, settings)
    pareto, infeasible = _pareto(surface, archive, offset, model, rows, cols)
    if not pareto:
        raise PlanningError(f"internal error: all {infeasible} archived paths break the turn or leg rules")
    chosen = choose(pareto, settings.selection_rule)
    half = np.zeros(5)
    path_measures(chosen.cells - offset, chosen.mid_index, len(chosen.cells) - 1, *layers,
                  buf_r, buf_c, buf_l, half)
    hc, hr = cost_risk(half, w)
    return TripletResult(chosen, half, chosen.cost + chosen.risk, hc + hr, hr, pareto,
                         settings.generations, time.perf_counter() - t0, history, infeasible)


def _guides(window, s, m, e, weights, limit, settings, cap, turn_radius_cells=0.0):
    """The guide paths of the first population (guide.py), as (cells (g, cap, 2), lengths,
    mid indices): the lattice optimum for the goal's weights and, for each of `knee_guides`,
    for its risk weights scaled by that factor, paths nearer the front's low-cost end; each
    leg long enough for the vehicle's turns (turn_radius_cells)."""
    wanted = []
    if settings.guide_factor >= 1:
        wanted.append(weights)
        wanted += [Weights(weights.alpha, weights.beta, weights.delta * k, weights.lambda_kill * k, weights.omega * k)
                   for k in settings.knee_guides if k > 0]
    found = [coarse_guide(window, s, m, e, w, limit, settings.guide_factor, settings.guide_margin,
                          settings.guide_reach, turn_radius_cells) for w in wanted]
    found = [f for f in found if f is not None and len(f[0]) <= cap]
    guides = np.zeros((max(1, len(found)), cap, 2), np.int64)
    for g, (cells, _) in enumerate(found):
        guides[g, :len(cells)] = cells
    return (guides, np.array([len(f[0]) for f in found], np.int64), np.array([f[1] for f in found], np.int64))


def window_growth(cells, margin):
    """Cells the search window adds around the triplet's box: half its size, at least `margin`."""
    pts = np.asarray(cells)
    return max(margin, int(max(np.ptp(pts[:, 0]), np.ptp(pts[:, 1]))) // 2)


def _search_window(surface, cells, margin):
    """The triplet's bounding box grown by half its size (at least `margin` cells): small
    layer windows stay in cache, which makes the evaluation several times faster than on a
    whole 1000 x 1000 DEM. Returns (offset, rows, cols, the window's layers + cell size)."""
    pts = np.array(cells)
    grow = window_growth(pts, margin)
    r0 = max(0, int(pts[:, 0].min()) - grow)
    c0 = max(0, int(pts[:, 1].min()) - grow)
    r1 = min(surface.rows, int(pts[:, 0].max()) + grow + 1)
    c1 = min(surface.cols, int(pts[:, 1].max()) + grow + 1)
    layers = tuple(np.ascontiguousarray(a[r0:r1, c0:c1]) for a in
                   (surface.elevation, surface.detect, surface.kill, surface.terrain)) + (surface.cell_size,)
    return np.array([r0, c0], np.int64), r1 - r0, c1 - c0, layers


def _polish(archive, window, model, ws, settings):
    """Polish the archive's best weighted paths and offer the results to the archive."""
    AP, AN, AM, AMEAS, AOBJ, acount = archive
    count = int(acount[0])
    ranked = np.argsort(AOBJ[:count, 0] + AOBJ[:count, 1])[:settings.polish_paths]
    candidates = [(AP[a].copy(), AN[a], AM[a]) for a in ranked]
    for pts, n, mid_at in candidates:
        n, mid_at = moea.polish(pts, n, mid_at, window, model, ws, settings.polish_passes, settings.polish_reach)
        meas = np.zeros(5)
        path_measures(pts, 0, n - 1, *window, ws.buf_r, ws.buf_c, ws.buf_l, meas)
        moea.archive_add(AP, AN, AM, AMEAS, AOBJ, acount, pts, n, mid_at, meas,
                         np.array(cost_risk(meas, model.weights)))


def _pareto(surface, archive, offset, model, rows, cols):
    """(the archive as ParetoPaths in map cells and metres, cheapest first; how many archived
    paths were left out). Every path is checked against the turn limit, the shortest leg
    and the map: one that breaks a rule is a planner bug, counted (the benchmark's
    feasible_fraction) and never handed on."""
    AP, AN, AM, AMEAS, AOBJ, acount = archive
    pareto, infeasible = [], 0
    for a in range(int(acount[0])):
        if first_violation(AP[a], AN[a], model.limit, model.min_leg, rows, cols) >= 0:
            infeasible += 1
            continue
        cells = AP[a, :AN[a]] + offset
        pareto.append(ParetoPath(float(AOBJ[a, 0]), float(AOBJ[a, 1]), AMEAS[a].copy(), cells,
                                 surface.centres_of(cells), int(AM[a])))
    pareto.sort(key=lambda p: p.cost)
    return pareto, infeasible


def choose(pareto, rule):
    """The path handed to the router. min_weighted (default): least cost + risk, i.e. the
    aggregate of all five weighted measures; min_cost / min_risk: an end of the front."""
    if rule == "min_cost":
        return min(pareto, key=lambda p: (p.cost, p.risk))
    if rule == "min_risk":
        return min(pareto, key=lambda p: (p.risk, p.cost))
    return min(pareto, key=lambda p: p.cost + p.risk)
