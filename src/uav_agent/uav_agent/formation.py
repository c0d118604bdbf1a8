"""Formation parameters (Formation.par of 4.3.2, here config/formation.yaml) and the initial
sausage-link layout: a stack of diamond tessellations, levels offset half a step, the
leading rows forming the first sub-swarm (percentPath allocation)."""
import math
from dataclasses import dataclass, fields

import numpy as np

from sim_clock.protocol import SyncTiming
from terrain_server.params_file import ParamsFileError, read_parameters

from . import model as m
from .airframe import turn_rate
from .reference import gust_modes


class SwarmInputError(ValueError):
    """Bad formation parameters, routes or mission input, with the place named."""


@dataclass
class Formation:
    # The thesis' names (4.3.2).
    NumInitUavs: int = SyncTiming.NumInitUavs
    swarmHeight: int = 1            # vertical layers
    swarmWidth: int = 5             # UAVs across the centre layer
    swarmAltitude: float = 150.0    # m AGL of the centre layer
    swarmSeparation: float = 35.36  # m between members at 45 degrees (b / sqrt 2)
    simTimeInterval: float = SyncTiming.simTimeInterval    # s per step
    uavSpeed: float = 30.0          # m/s cruise
    percentPath: tuple = (60.0, 10.0, 10.0, 10.0, 10.0)   # % of the swarm in each sub-swarm
    # Behaviour settings the thesis names in its text (3.5.2, 7.3).
    syncPeriod: float = SyncTiming.syncPeriod        # s between scheduled synchronisations
    syncDuration: float = SyncTiming.syncDuration    # s a synchronisation lasts (swarmUnSync after it)
    syncAngle: float = 22.5         # deg of heading change that triggers a sync (pi/8)
    turnAngle: float = 22.5         # deg: a waypoint turning more than this is a turn point
    maxSpeedChange: float = 0.1     # fraction of the speed per step
    minSpeed: float = 20.0          # m/s
    maxSpeed: float = 40.0          # m/s
    maxBank: float = 40.0           # deg; turn-rate limit g tan(bank) / cruise speed
    maxClimbRate: float = 10.0      # m/s
    cohesionWeight: float = 0.2     # r1
    separationWeight: float = 0.2   # r2
    targetWeight: float = 0.8       # r3 while synchronised (1.0 in warp)
    ruleDeadband: float = 0.0      # r1 / r2 act only beyond this relative separation error
    speedGain: float = 2.0
    laneLookahead: float = 150.0    # m, pursuit look-ahead along the lane
    captureRadius: float = 150.0    # m beyond its lane offset: the waypoint counts as passed
    neighbourRange: float = 3.0     # in b: farther UAVs are not detected
    shadowAngle: float = 30.0       # deg
    levelTolerance: float = 0.25    # in b: a UAV this far behind still counts as level
    climbTau: float = 3.0           # s
    terrainLookahead: float = 4.0   # s
    terrainFollowing: bool = True
    sameSubswarmNeighbours: bool = True  # neighbours only within one's own sub-swarm
    # Beyond the thesis (7.3): the rule set and the flight model.
    rules: str = "slot"             # slot: hold the designed slot; thesis: r1-r3 as in 3.5.2
    flight_model: str = "fixed_wing"  # fixed_wing: bank, airspeed, wind; thesis: 3.5.2 kinematics
    stallSpeed: float = 15.0        # m/s; the fixed wing flies at least 1.2 x this
    maxAccel: float = 2.0           # m/s^2, longitudinal acceleration limit (fixed wing)
    maxRollRate: float = 45.0       # deg/s (fixed wing)
    maxFlightPathAngle: float = 20.0  # deg (fixed wing)
    maxDescentRate: float = 8.0     # m/s (fixed wing)
    terrainHorizon: float = 40.0    # s of ground track ahead the fixed wing clears at the climb limit
    windEast: float = 0.0           # steady wind, velocity of the air over ground, m/s
    windNorth: float = 0.0
    gustAmplitude: float = 0.0      # RMS of the seeded gusts per axis, m/s
    gustLength: float = 800.0       # typical gust wavelength, m
    gustSeed: int = 1
    slotGain: float = 0.3           # slot rules: velocity command per metre of slot error, 1/s
    headingGain: float = 1.0        # slot rules: turn-rate command per rad of heading error, 1/s
    neighbourWeight: float = 0.5    # slot rules: share of the neighbours' common slot error followed
    slotSpeed: float = 6.0          # slot rules: largest correction speed, m/s
    separationRadius: float = 0.6   # slot rules: neighbours nearer than this (in b) are pushed away
    flyOverAngle: float = 50.0      # deg: sharper route turns are flown over the waypoint
    turnSpeedMargin: float = 2.0    # m/s of the airspeed envelope kept free in formation turns
    bandClimbRate: float = 2.0      # m/s: climb into and out of a deconfliction band

    @property
    def slot_rules(self) -> bool:
        return self.rules == "slot"

    @property
    def fixed_wing(self) -> bool:
        return self.flight_model == "fixed_wing"

    def airspeed_range(self):
        """(lowest, highest) airspeed the flight model flies, m/s."""
        low = max(self.minSpeed, 1.2 * self.stallSpeed) if self.fixed_wing else self.minSpeed
        return low, self.maxSpeed

    def turn_speed_margin(self):
        """m/s of the airspeed envelope a formation's turns keep free, at each end: the set
        margin, two gust amplitudes and 30 % of the steady wind."""
        return self.turnSpeedMargin + 2.0 * self.gustAmplitude + 0.3 * math.hypot(self.windEast, self.windNorth)

    @property
    def b(self) -> float:
        """The separation b of 3.5.2: lateral and fore-aft distance of co-planar members."""
        return self.swarmSeparation * math.sqrt(2.0)

    def validate(self):
        def need(ok, name, what):
            if not ok:
                raise SwarmInputError(f"formation parameter {name}={getattr(self, name)!r}: {what}")
        for name, what in SyncTiming(self.NumInitUavs, self.simTimeInterval, self.syncPeriod,
                                     self.syncDuration).problems():
            need(False, name, what)
        need(self.swarmHeight >= 1, "swarmHeight", "must be at least 1 layer")
        need(self.swarmWidth >= 1, "swarmWidth", "must be at least 1 UAV")
        need(self.swarmSeparation > 0, "swarmSeparation", "must be positive (metres)")
        need(0 < self.minSpeed <= self.uavSpeed <= self.maxSpeed, "uavSpeed",
             f"must lie within minSpeed {self.minSpeed} and maxSpeed {self.maxSpeed}")
        need(len(self.percentPath) >= 1 and all(p >= 0 for p in self.percentPath)
             and sum(self.percentPath) > 0, "percentPath", "needs non-negative shares, sum > 0")
        need(0 < self.maxSpeedChange <= 1, "maxSpeedChange", "must lie in (0, 1]")
        need(0 < self.maxBank < 89, "maxBank", "must lie in (0, 89) degrees")
        need(self.maxClimbRate > 0, "maxClimbRate", "must be positive")
        need(self.neighbourRange > 0, "neighbourRange", "must be positive (in b)")
        need(self.swarmAltitude - (self.swarmHeight - 1) * self.b / 4 > 0, "swarmAltitude",
             "puts the lowest layer at or below the ground")
        need(self.climbTau > 0, "climbTau", "must be positive")
        need(self.rules in ("slot", "thesis"), "rules", "must be 'slot' or 'thesis'")
        need(self.flight_model in ("fixed_wing", "thesis"), "flight_model",
             "must be 'fixed_wing' or 'thesis'")
        need(self.stallSpeed > 0 and 1.2 * self.stallSpeed < self.maxSpeed, "stallSpeed",
             f"must be positive and 1.2 x it below maxSpeed {self.maxSpeed}")
        low, high = self.airspeed_range()
        need(low <= self.uavSpeed <= high, "uavSpeed",
             f"must lie within the airspeed envelope {low:g} .. {high:g} m/s")
        for name in ("maxAccel", "maxRollRate", "maxDescentRate", "terrainHorizon", "gustLength",
                     "slotGain", "headingGain", "slotSpeed", "bandClimbRate"):
            need(getattr(self, name) > 0, name, "must be positive")
        need(0 < self.maxFlightPathAngle < 60, "maxFlightPathAngle", "must lie in (0, 60) degrees")
        need(self.gustAmplitude >= 0, "gustAmplitude", "must not be negative")
        need(0 <= self.neighbourWeight <= 1, "neighbourWeight", "must lie in [0, 1]")
        need(0 <= self.separationRadius < 1, "separationRadius", "must lie in [0, 1) (in b)")
        need(0 <= self.flyOverAngle <= 180, "flyOverAngle", "must lie in [0, 180] degrees")
        need(self.turnSpeedMargin >= 0, "turnSpeedMargin", "must not be negative")
        wind = math.hypot(self.windEast, self.windNorth) + 2 * self.gustAmplitude
        need(wind < low, "windEast", f"a wind of {wind:.1f} m/s (steady + 2 x gusts) is not "
             f"below the lowest airspeed {low:g} m/s: the swarm could not hold a track")
        return self

    def subswarm_sizes(self, num_uavs=None):
        """UAVs per sub-swarm from percentPath (largest remainders), summing to the swarm."""
        n = self.NumInitUavs if num_uavs is None else num_uavs
        shares = np.asarray(self.percentPath, dtype=float)
        exact = shares / shares.sum() * n
        sizes = np.floor(exact).astype(int)
        for i in np.argsort(-(exact - sizes), kind="stable")[: n - sizes.sum()]:
            sizes[i] += 1
        return [int(s) for s in sizes]

    def params(self, terrain=None) -> np.ndarray:
        """The parameter vector of model.step; terrain = (elevation, grid) or None."""
        p = np.zeros(m.PARAM_SIZE)
        p[m.P_DT] = self.simTimeInterval
        p[m.P_SPEED] = self.uavSpeed
        p[m.P_MIN_SPEED] = self.minSpeed
        p[m.P_MAX_SPEED] = self.maxSpeed
        p[m.P_MAX_SPEED_CHANGE] = self.maxSpeedChange
        p[m.P_MAX_TURN_RATE] = turn_rate(self.uavSpeed, math.radians(self.maxBank))
        p[m.P_MAX_CLIMB_RATE] = self.maxClimbRate
        p[m.P_ALTITUDE] = self.swarmAltitude
        p[m.P_B] = self.b
        p[m.P_W_COHESION] = self.cohesionWeight
        p[m.P_W_SEPARATION] = self.separationWeight
        p[m.P_W_TARGET] = self.targetWeight
        p[m.P_SYNC_ANGLE] = math.radians(self.syncAngle)
        p[m.P_LOOKAHEAD] = self.laneLookahead
        p[m.P_RANGE] = self.neighbourRange * self.b
        p[m.P_SHADOW] = math.radians(self.shadowAngle)
        p[m.P_TERRAIN] = 1.0 if (self.terrainFollowing and terrain is not None) else 0.0
        p[m.P_SPEED_GAIN] = self.speedGain
        p[m.P_DEADBAND] = self.ruleDeadband
        p[m.P_CAPTURE] = self.captureRadius
        p[m.P_CLIMB_TAU] = self.climbTau
        p[m.P_TERRAIN_AHEAD] = self.terrainLookahead
        p[m.P_LEVEL_TOL] = self.levelTolerance
        p[m.P_RULES] = m.RULES_SLOT if self.slot_rules else m.RULES_THESIS
        p[m.P_FLIGHT] = m.FLIGHT_FIXED_WING if self.fixed_wing else m.FLIGHT_THESIS
        if self.fixed_wing:
            p[m.P_MIN_SPEED], p[m.P_MAX_SPEED] = self.airspeed_range()
            p[m.P_TERRAIN_AHEAD] = self.terrainHorizon
        p[m.P_MAX_ACCEL] = self.maxAccel
        p[m.P_MAX_ROLL_RATE] = math.radians(self.maxRollRate)
        p[m.P_MAX_BANK] = math.radians(self.maxBank)
        p[m.P_MAX_FPA] = math.radians(self.maxFlightPathAngle)
        p[m.P_MAX_DESCENT_RATE] = self.maxDescentRate
        p[m.P_WIND_X], p[m.P_WIND_Y] = self.windEast, self.windNorth
        p[m.P_SLOT_GAIN] = self.slotGain
        p[m.P_HEADING_GAIN] = self.headingGain
        p[m.P_NB_WEIGHT] = self.neighbourWeight
        p[m.P_SLOT_SPEED] = self.slotSpeed
        p[m.P_SEPARATION] = self.separationRadius * self.b
        modes = gust_modes(self.gustAmplitude, self.gustLength, self.gustSeed,
                           (self.windEast, self.windNorth)) if self.fixed_wing else np.zeros((0, 6))
        p[m.P_GUSTS] = len(modes)
        p[m.P_GUSTS + 1: m.P_GUSTS + 1 + modes.size] = modes.ravel()
        if terrain is not None:
            grid = terrain[1]
            p[m.P_X0], p[m.P_Y0], p[m.P_CELL] = grid.origin_x, grid.origin_y, grid.cell_size
        else:
            p[m.P_CELL] = 1.0
        return p


FORMATION_FIELDS = {f.name: f for f in fields(Formation)}


def formation_from_dict(values: dict, where: str = "formation") -> Formation:
    unknown = sorted(set(values) - set(FORMATION_FIELDS))
    if unknown:
        raise SwarmInputError(f"{where}: unknown formation parameter(s) {', '.join(unknown)}; "
                              f"known: {', '.join(FORMATION_FIELDS)}")
    kwargs = {}
    for name, value in values.items():
        default = FORMATION_FIELDS[name].default
        try:
            if isinstance(default, bool):
                if not isinstance(value, bool):
                    raise TypeError("expected true or false")
                kwargs[name] = value
            elif isinstance(default, tuple):
                kwargs[name] = tuple(float(v) for v in value)
            else:
                kwargs[name] = type(default)(value)
        except (TypeError, ValueError) as exc:
            raise SwarmInputError(f"{where}: parameter {name}={value!r}: {exc}") from None
    return Formation(**kwargs).validate()


def load_formation(path: str, overrides: dict = None) -> Formation:
    """The `/**` ros__parameters section of config/formation.yaml (a ROS parameter file, so
    the agent and clock nodes take it with --params-file), with optional overrides; an empty
    path: the Formation's defaults (which config/formation.yaml spells out) with them."""
    try:
        values = read_parameters(path) if path else {}
    except ParamsFileError as exc:
        raise SwarmInputError(f"formation file: {exc}") from None
    values.update(overrides or {})
    return formation_from_dict(values, where=f"formation file {path}")


@dataclass
class Layout:
    """Initial slots of the swarm, UAV id order = front to back."""
    body: np.ndarray        # (n, 3) forward, left, up offsets from the lead slot, metres
    subswarm: np.ndarray    # (n,) sub-swarm index of each UAV
    lane: np.ndarray        # (n,) lateral lane offset, metres (left +)
    layer_z: np.ndarray     # (n,) vertical offset of the layer, metres


def layout(formation: Formation, sizes, separate_subswarms=None) -> Layout:
    """Sausage-link layout: rows of the diamond lattice (half-b steps fore-aft, alternating
    column parity), each row filled across all layers, front row first; the first sizes[0]
    UAVs form sub-swarm 0 (the leading section), and so on. With separate_subswarms (the
    slot rules' default) each sub-swarm starts on a row of its own with one empty row before
    it, so no two sub-swarms share a row and each can turn about its own centre."""
    if separate_subswarms is None:
        separate_subswarms = formation.slot_rules
    n = int(sum(sizes))
    b = formation.b
    half_w = formation.swarmWidth - 1           # column index m spans -half_w..half_w
    layers = [h - (formation.swarmHeight - 1) / 2.0 for h in range(formation.swarmHeight)]
    slots = []
    row = 0
    group_ends = np.cumsum(sizes)
    group = 0
    while len(slots) < n:
        for level_index, level in enumerate(layers):
            for col in range(-half_w, half_w + 1):
                if (col + row + level_index) % 2 == 0:
                    if separate_subswarms and len(slots) == group_ends[group]:
                        break
                    slots.append((-row * b / 2.0, col * b / 2.0, level * b / 2.0))
        row += 1
        if separate_subswarms:
            while group < len(sizes) and len(slots) >= group_ends[group]:
                group += 1
                if group < len(sizes) and len(slots) < n:
                    row += 1                    # an empty row between two sub-swarms
    body = np.array(slots[:n], dtype=float).reshape(n, 3)
    subswarm = np.repeat(np.arange(len(sizes)), sizes)
    return Layout(body, subswarm, body[:, 1].copy(), body[:, 2].copy())
