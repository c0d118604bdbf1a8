"""The triplet planning problem: layers, weights, vehicle model and planner settings."""
import math
from dataclasses import dataclass

import numpy as np

from terrain_server.layers import LayerParams
from uav_agent.airframe import turn_radius
from uav_agent.formation import Formation

MIN_TURN_LIMIT = math.radians(45.0)   # the repair octagon's exterior angle (repair.py)


class PlanningError(ValueError):
    """Bad planner input (goal, settings or layers); the message names what is wrong."""


@dataclass(frozen=True)
class Weights:
    """Weights of eq. 3.1 (cost) and 3.2 (risk)."""
    alpha: float = 1.0          # per metre of path
    beta: float = 1.0           # per metre climbed
    delta: float = 1000.0       # per crossed cell seen by a threat
    lambda_kill: float = 3000.0 # per crossed cell inside a kill ring (lethality-weighted)
    omega: float = 1.0          # per observer that sees a crossed cell (hideability)

    def as_array(self):
        return np.array([self.alpha, self.beta, self.delta, self.lambda_kill, self.omega])

    def validate(self):
        for name, value in self.__dict__.items():
            if not math.isfinite(value) or value < 0:
                raise PlanningError(f"weights.{name}: must be a finite number >= 0, got {value}")
        if not any(self.__dict__.values()):
            raise PlanningError("weights: at least one weight must be > 0")


@dataclass(frozen=True)
class VehicleModel:
    """Fixed-wing turn model (thesis 7.2): a heading change of at most `turn_limit` per
    waypoint, flown as a coordinated turn at `max_bank`; a leg must be long enough to hold
    the turn arcs at both of its ends. The vehicle is the one the formation flies: its speed
    and bank are the formation's uavSpeed and maxBank (of_formation; the defaults are the
    Formation's), its turn radius the airframe's rule (uav_agent.airframe)."""
    speed: float = Formation.uavSpeed                    # m/s
    max_bank: float = math.radians(Formation.maxBank)    # rad
    turn_limit: float = MIN_TURN_LIMIT                   # rad, largest heading change at a waypoint

    @classmethod
    def of_formation(cls, formation, turn_limit=MIN_TURN_LIMIT) -> "VehicleModel":
        """The vehicle of a uav_agent Formation: its cruise speed and bank limit."""
        return cls(float(formation.uavSpeed), math.radians(formation.maxBank), turn_limit)

    @property
    def turn_radius(self):
        return turn_radius(self.speed, self.max_bank)

    @property
    def min_leg(self):
        """Metres: two half-arcs of the sharpest legal turn, R tan(turn_limit / 2) each: what
        a leg between two turns at the limit needs (evaluate.first_violation: a leg between
        gentler turns needs less)."""
        return 2.0 * self.turn_radius * math.tan(self.turn_limit / 2.0)

    def validate(self):
        if not (0 < self.turn_limit <= math.pi):
            raise PlanningError(f"turn_limit: must be in (0, pi] rad, got {self.turn_limit}")
        if self.turn_limit < MIN_TURN_LIMIT - 1e-9:
            raise PlanningError(
                f"turn_limit: {math.degrees(self.turn_limit):g} deg is below the "
                f"{math.degrees(MIN_TURN_LIMIT):g} deg the planner supports "
                "(its repair turns a sharp waypoint round an octagon, 45 deg per vertex)")
        if not (self.speed > 0 and 0 < self.max_bank < math.pi / 2):
            raise PlanningError(f"vehicle: speed > 0 and 0 < max_bank < pi/2 needed, "
                                f"got {self.speed} m/s, {self.max_bank} rad")


@dataclass
class PlannerSettings:
    population: int = 50
    generations: int = 50
    p_add: float = 0.36                      # mutation operator probabilities (add > delete)
    p_delete: float = 0.30
    p_alter: float = 0.34
    init_spread: int = 5                     # random points within +-5 cells of segment midpoints
    cells_per_init_point: float = 10.0       # one initial random point per 10 cells of distance
    alter_cells: int = 3                     # bound of the alter displacement, cells
    selection_quota: tuple = (9, 7, 5, 2, 2) # selected of each quintile (top first); half of 50
    archive_size: int = 100
    selection_rule: str = "min_weighted"     # min_weighted | min_cost | min_risk
    explore: str = "segment_replace"         # none | segment_replace (Xiao) | migrants
    explore_rate: float = 0.1                # share of offspring made by the exploratory operator
    max_points: int = 96                     # waypoint capacity of a chromosome
    guide_factor: int = 1                    # lattice guide path in the first population: 0 off,
                                             # 1 on the planning grid, k > 1 on a grid k times coarser
    guide_margin: int = 14                   # the guide's search box: triplet box + this many (guide) cells
    guide_reach: int = 1                     # the guide's lattice moves: 1 king moves (8 headings), 2 +knight (16)
    knee_guides: tuple = (0.1, 0.3)          # more guides: the lattice optimum with the risk weights x each
                                             # (the front's knee, its low-cost side); () or 0s: none
    window_margin: int = 20                  # search window: triplet box + max(this, half its size) cells
    polish_passes: int = 20                  # local search after the MOEA (0 = thesis MOEA only)
    polish_paths: int = 1                    # how many of the best weighted archive paths to polish
    polish_reach: int = 2                    # waypoint moves of up to this many cells

    RULES = ("min_weighted", "min_cost", "min_risk")
    EXPLORE = ("none", "segment_replace", "migrants")

    def validate(self):
        if not 4 <= self.population <= 1000:
            raise PlanningError(f"population: must be in [4, 1000], got {self.population}")
        if not 1 <= self.generations <= 5000:
            raise PlanningError(f"generations: must be in [1, 5000], got {self.generations}")
        if self.selection_rule not in self.RULES:
            raise PlanningError(f"selection_rule: '{self.selection_rule}' is not one of {', '.join(self.RULES)}")
        if self.explore not in self.EXPLORE:
            raise PlanningError(f"explore: '{self.explore}' is not one of {', '.join(self.EXPLORE)}")
        probs = (self.p_add, self.p_delete, self.p_alter)
        if min(probs) < 0 or sum(probs) <= 0:
            raise PlanningError(f"mutation probabilities must be >= 0 and not all 0, got {probs}")
        if not (0 <= self.guide_factor <= 16 and 1 <= self.guide_margin <= 200 and 1 <= self.guide_reach <= 5):
            raise PlanningError(f"guide: factor in [0, 16], margin in [1, 200] and reach in [1, 5] needed, got "
                                f"{self.guide_factor}, {self.guide_margin}, {self.guide_reach}")
        if len(self.knee_guides) > 4 or not all(0 <= k <= 1 for k in self.knee_guides):
            raise PlanningError(f"knee_guides: at most 4 risk factors in [0, 1] (0: none), got {list(self.knee_guides)}")
        if len(self.selection_quota) != 5 or min(self.selection_quota) < 0:
            raise PlanningError(f"selection_quota: five counts >= 0 needed, got {self.selection_quota}")


@dataclass
class Surface:
    """The layers a planner needs, on the planning grid (row 0 north)."""
    elevation: np.ndarray
    detect: np.ndarray
    kill: np.ndarray
    terrain: np.ndarray
    cell_size: float
    clearance: float = LayerParams.clearance    # metres AGL: the terrain server's set clearance
    content_hash: str = ""
    origin_x: float = 0.0
    origin_y: float = 0.0

    def __post_init__(self):
        for name in ("elevation", "detect", "kill", "terrain"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name), dtype=np.float64))
        shapes = {getattr(self, n).shape for n in ("elevation", "detect", "kill", "terrain")}
        if len(shapes) != 1 or len(next(iter(shapes))) != 2:
            raise PlanningError(f"layers: all four must be 2-D of one shape, got {shapes}")

    @property
    def rows(self):
        return self.elevation.shape[0]

    @property
    def cols(self):
        return self.elevation.shape[1]

    @classmethod
    def from_layers(cls, layers):
        """From terrain_server.layers.Layers."""
        return cls(layers.elevation, layers.detect, layers.kill, layers.terrain,
                   layers.grid.cell_size, layers.params.clearance, layers.content_hash,
                   layers.grid.origin_x, layers.grid.origin_y)

    def cell_of(self, x, y):
        """(row, col) of map point (x, y), or a PlanningError if it is off the grid or NaN."""
        if not (math.isfinite(x) and math.isfinite(y)):
            raise PlanningError(f"point ({x}, {y}): coordinates must be finite")
        col = math.floor((x - self.origin_x) / self.cell_size)
        row = self.rows - 1 - math.floor((y - self.origin_y) / self.cell_size)
        if not (0 <= row < self.rows and 0 <= col < self.cols):
            raise PlanningError(
                f"point ({x:.1f}, {y:.1f}) m is off the map [{self.origin_x:.0f}, "
                f"{self.origin_x + self.cols * self.cell_size:.0f}] x [{self.origin_y:.0f}, "
                f"{self.origin_y + self.rows * self.cell_size:.0f}] m")
        return row, col

    def centre_of(self, row, col):
        return (self.origin_x + (col + 0.5) * self.cell_size,
                self.origin_y + (self.rows - row - 0.5) * self.cell_size)

    def centres_of(self, cells):
        """centre_of for an (n, 2) array of (row, col): an (n, 2) array of (x, y)."""
        cells = np.asarray(cells)
        return np.column_stack((self.origin_x + (cells[:, 1] + 0.5) * self.cell_size,
                                self.origin_y + (self.rows - cells[:, 0] - 0.5) * self.cell_size))


class PlannedSurfaces:
    """The Surface a plan is made on for each set of known threats and avoid margin, cached:
    Surface.from_layers of the terrain Layers' `planned` (a revealed pop-up threat's kill ring
    avoided). One cache for the planner node's goals and the router's re-plans alike."""

    def __init__(self, layers):
        self.layers, self.cache = layers, {}

    @staticmethod
    def key(known) -> tuple:
        return tuple(sorted({int(k) for k in known}))

    def revealed(self, known) -> tuple:
        """The hidden (pop-up) threats among `known`: what a planner must be told."""
        return tuple(k for k in self.key(known) if self.layers.threats[k].hidden)

    def __call__(self, known, margin_m) -> Surface:
        key = (self.key(known), float(margin_m))
        if key not in self.cache:
            self.cache[key] = Surface.from_layers(self.layers.planned(key[0], margin_m))
        return self.cache[key]
