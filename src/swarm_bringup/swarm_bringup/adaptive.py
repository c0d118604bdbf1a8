"""An adaptive mission flown by the batch engine (no ROS): the take-off plan, the monitor's
events at every checkpoint, the router's re-planning into plan revisions, and what the
mission served. Three policies fly the same mission and the same events:

- `adaptive`: the take-off plan (the router's GVR on triplet costs, the targets and threats
  known at take-off), re-planned in flight whenever a sub-swarm is gone, a target of
  opportunity is found or a pop-up threat reveals itself;
- `frozen`: the same take-off plan, never revised (the behaviour before plan revisions);
- `clairvoyant`: the upper reference: a plan made before take-off with every event that can be
  known known (hidden targets and threats, which sub-swarm is lost when), re-planned in flight
  like the adaptive one only for what no plan can know, a sub-swarm shot down to its last UAV
  (attrition draws depend on the track flown).

Value served is counted on the flown track (lock-step: every tick): a target is served when a
flying UAV of a sub-swarm passes within the target radius while a plan in force has that
sub-swarm serve it.
"""
from dataclasses import dataclass, field, replace
import math
import time

import numpy as np

from path_planner.problem import Surface
from router.mission import MissionError
from router.monitor import Monitor, World
from router.offline import route_mission, swarm_routes
from router.replan import Fleet, TripletPaths, flight_s, replan, revision_of
from router.retask import DROP_CAPACITY, DROP_UNREACHABLE
from uav_agent import model as m
from uav_agent.batch import Checkpoint, checkpoint_steps, run_batch
from uav_agent.reference import turn_limits
from uav_agent.revision import reference_pose
from uav_agent.swarm import build_swarm, subswarm_body

POLICIES = ("adaptive", "frozen", "clairvoyant")
REPLAN_ON = ("target_found", "threat_revealed")     # and a sub-swarm gone (no UAV left flying)


@dataclass
class Inputs:
    mission: object            # router.mission.Mission
    layers: object             # terrain_server Layers with every threat (the terrain's, then the mission's)
    hidden_threats: np.ndarray  # (threats,) bool
    formation: object          # uav_agent Formation (NumInitUavs = the mission's UAVs)
    planner: tuple             # (PlannerSettings, VehicleModel, Weights)


@dataclass
class Flight:
    policy: str
    value_served: float
    value_total: float
    targets: dict              # target id -> dict(served, subswarm, reason)
    revisions: list            # dict(number, tick, cause, changed, latency_s)
    lost: dict                 # cause -> UAVs
    uavs_home: int
    uavs: int
    killzone_uav_steps: int = 0         # after the revision that avoids a revealed threat (avoidable)
    killzone_uav_steps_unavoidable: int = 0
    triplets_planned: int = 0
    wall_s: float = 0.0
    events: list = field(default_factory=list)
    decisions: tuple = None    # with record_decisions: (take-off SwarmSetup, {tick: Checkpoint}, duration_s)


def load_inputs(mission_file, terrain_file="config/terrain.yaml", formation_file="config/formation.yaml",
                planner_file="config/planner.yaml", dem=None, formation_overrides=None) -> Inputs:
    """Inputs of a mission file on the terrain of terrain_file (or the DEM `dem`), with the
    terrain's threats and then the mission's own (hidden ones are pop-up threats)."""
    from path_planner.config import load_planner_yaml
    from router.mission import load_mission
    from terrain_server.layers import load_or_compute
    from terrain_server.scenario import build_terrain, load_threats
    from terrain_server.summary import settings_from_yaml
    from terrain_server.threats import parse_threats
    from uav_agent.formation import load_formation

    mission = load_mission(mission_file) if isinstance(mission_file, str) else mission_file
    settings, cache_dir = settings_from_yaml(terrain_file)
    if dem:
        settings.source = dem
    terrain = build_terrain(settings)
    threats = load_threats(settings.threats_file, terrain)
    extra = parse_threats(mission.threats, terrain.grid, where=f"mission {mission.name}: threats")
    names = {t.name for t in threats}
    clash = [t.name for t in extra if t.name in names]
    if clash:
        raise MissionError(f"mission {mission.name}: threats: {clash} already named by the terrain's threats")
    hidden = np.array([False] * len(threats) + [t.name in mission.hidden_threats for t in extra], dtype=bool)
    layers = load_or_compute(terrain, threats + extra, settings.layer_params(), cache_dir)
    for t in np.flatnonzero(~terrain.grid.contains(mission.targets[:, 0], mission.targets[:, 1])):
        raise MissionError(f"mission {mission.name}: targets[{t}] ({mission.targets[t, 0]:.0f}, "
                           f"{mission.targets[t, 1]:.0f}) m is off the map")
    overrides = dict(formation_overrides or {})
    overrides["NumInitUavs"] = int(sum(mission.subswarm_uavs))
    formation = load_formation(formation_file, overrides)
    return Inputs(mission, layers, hidden, formation, load_planner_yaml(planner_file))


def fly(inputs: Inputs, policy: str, optimistic=False, progress=None, record_decisions=False) -> Flight:
    """Fly the mission with one of POLICIES. record_decisions keeps every checkpoint's
    decision, so that the same flight can be replayed (on agents over the bus, or the graph)."""
    if policy not in POLICIES:
        raise ValueError(f"policy must be one of {POLICIES}, not {policy!r}")
    t0 = time.perf_counter()
    mission, layers, f = inputs.mission, inputs.layers, inputs.formation
    settings, vehicle, weights = inputs.planner
    everything = policy == "clairvoyant"
    known = range(len(layers.threats)) if everything else np.flatnonzero(~inputs.hidden_threats)
    surfaces = {}

    def surface_of(threats):
        key = tuple(sorted(int(k) for k in threats))
        if key not in surfaces:
            surfaces[key] = Surface.from_layers(layers.known(key))
        return surfaces[key]

    paths = {}

    def paths_of(threats):
        key = tuple(sorted(int(k) for k in threats))
        if key not in paths:
            paths[key] = TripletPaths(surface_of(key), weights, vehicle, settings, mission.router.get("seed", 1))
        return paths[key]

    grid = layers.grid
    cell = grid.cell_size
    depot = np.asarray(mission.depot, dtype=float)
    xy = mission.targets
    demand = mission.demand[1:]
    serving, routes, sizes, fly_over = _take_off_plan(mission, surface_of(np.flatnonzero(~inputs.hidden_threats)),
                                                      grid, settings, vehicle)
    flown_ids = list(range(len(routes)))
    if everything:      # the same sub-swarms take off, with every knowable event known
        serving, routes, sizes, fly_over, flown_ids = _clairvoyant_plan(mission, f, paths_of(known), cell, flown_ids)
    setup = build_swarm(f, routes, (layers.elevation.astype(np.float64), grid), sizes, fly_over)
    dt = f.simTimeInterval
    for s in range(len(sizes)):
        end_s = flight_s(setup, Fleet(s, (*mission.depot, math.nan), 0, math.inf, setup.timing.cruise[s]),
                         routes[s], fly_over[s])
        if end_s > mission.endurance_s:
            raise MissionError(f"mission {mission.name}: sub-swarm {s}'s route takes {end_s:.0f} s, more than "
                               f"vehicles.endurance_s {mission.endurance_s:.0f} s")
    period = checkpoint_steps(f)
    world = World(xy, mission.hidden, mission.target_radius_m, mission.adaptive.sensor_range_m, layers.threats,
                  inputs.hidden_threats, layers.threat_masked_agl, grid, layers.params.clearance,
                  mission.adaptive.attrition, mission.adaptive.seed, _flown_events(mission, flown_ids, setup))
    monitor = Monitor(world, period, dt)
    if everything:
        monitor.known_targets = set(range(len(xy)))
        monitor.known_threats = set(range(len(layers.threats)))
    history = [(0, {s: list(t) for s, t in serving.items()})]     # (tick, serving) of each plan in force
    revisions, lost_by = [], {}
    dropped = {}
    state = dict(serving={s: list(t) for s, t in serving.items()}, gone=set())

    def checkpoint(tick, states, flying, now_setup):
        happened = monitor.check(tick, now_setup, flying, state["serving"])
        lost = []
        for h in happened:
            if h.kind in ("shot_down", "lost"):
                cause = "threat" if h.kind == "shot_down" else "scripted"
                lost += list(h.uavs)
                lost_by[cause] = lost_by.get(cause, 0) + len(h.uavs)
        still = flying.copy()
        still[lost] = False
        gone = {s for s in state["serving"] if s not in state["gone"]
                and not np.any(still & (now_setup.layout.subswarm == s))}
        state["gone"] |= gone
        causes = sorted({h.kind for h in happened if h.kind in REPLAN_ON} | ({"subswarm_gone"} if gone else set()))
        if policy == "frozen" or not mission.adaptive.replan or not causes:
            return Checkpoint(lost)
        started = time.perf_counter()
        fleet = []
        for s in sorted(state["serving"]):
            if s in state["gone"]:
                continue
            served = sum(int(demand[t]) for t, (by, _) in monitor.reached.items() if by == s)
            cruise = now_setup.timing.cruise[s] if now_setup.timing is not None else f.uavSpeed
            fleet.append(Fleet(s, reference_pose(now_setup, s, tick), mission.capacity - served,
                               mission.endurance_s - tick * dt, cruise))
        open_targets = sorted(monitor.known_targets - set(monitor.reached) - set(dropped_for_good(dropped)))
        radius = max((_turn_radius(now_setup, fl.subswarm, fl.cruise) for fl in fleet), default=0.0)
        out = replan(fleet, open_targets, xy, demand, mission.value, depot, paths_of(monitor.known_threats).paths,
                     now_setup, cell, radius)
        dropped.clear()
        dropped.update(out.dropped)
        revealed = [h.threat for h in happened if h.kind == "threat_revealed"]
        changed = [fl.subswarm for fl in fleet if out.routes.get(fl.subswarm) != _remaining(state, monitor, fl.subswarm)
                   or _crosses(_route_ahead(now_setup, fl.subswarm, tick), layers.threats, revealed)]
        for s in state["gone"]:
            state["serving"][s] = [t for t in state["serving"][s] if monitor.reached.get(t, (None,))[0] == s]
        if not changed:
            return Checkpoint(lost)
        for s in changed:
            done = [t for t in state["serving"].get(s, []) if monitor.reached.get(t, (None,))[0] == s]
            state["serving"][s] = done + out.routes[s]
        number = len(revisions) + 1
        revision = revision_of(number, tick, "+".join(causes), out, changed, state["gone"])
        revisions.append(dict(number=number, tick=tick, cause=revision.cause, changed=changed,
                              latency_s=round(time.perf_counter() - started, 3),
                              dropped={int(t): r for t, r in out.dropped.items()}))
        history.append((tick, {s: list(t) for s, t in state["serving"].items()}))
        if progress:
            progress(f"{policy}: revision {number} at {tick * dt:.0f} s ({revision.cause}): sub-swarms {changed}, "
                     f"dropped {out.dropped}")
        return Checkpoint(lost, revision)

    duration = mission.duration_s
    decisions = {}

    def recorded(tick, states, flying, now_setup):
        decisions[tick] = checkpoint(tick, states, flying, now_setup)
        return decisions[tick]
    result = run_batch(setup, duration, optimistic=optimistic, checkpoint=recorded)
    ticks, position, _, alive, _ = result.track.arrays()
    targets = _served(history, ticks, position, alive, result.setup.layout.subswarm, xy, mission.target_radius_m)
    for t in range(len(xy)):
        entry = targets.setdefault(t, dict(served=False, subswarm=-1, reason=""))
        if not entry["served"]:
            entry["reason"] = dropped.get(t) or ("never found" if t not in monitor.known_targets else
                                                 "not reached" if any(t in sv.get(s, []) for _, sv in history
                                                                      for s in sv) else DROP_CAPACITY)
    value = float(sum(mission.value[t] for t, e in targets.items() if e["served"]))
    statuses = result.states[:, m.STATUS]
    reach = max(_half_width(setup, s) for s in range(len(sizes))) + grid.cell_size
    avoid, unavoidable = _killzone_steps(monitor, layers, ticks, position, alive, revisions,
                                         np.vstack([depot[None, :], xy]), world, reach)
    return Flight(policy, value, float(mission.value.sum()), targets, revisions, lost_by,
                  int(np.sum(statuses == m.STATUS_FINISHED)), setup.num_uavs, avoid, unavoidable,
                  sum(p.solved for p in paths.values()), time.perf_counter() - t0,
                  [h.__dict__ for h in monitor.log], (setup, decisions, duration) if record_decisions else None)


def dropped_for_good(dropped):
    """Targets never re-planned again: those no planner can plan."""
    return [t for t, why in dropped.items() if why == DROP_UNREACHABLE]


def _flown_events(mission, flown_ids, setup):
    """The mission's scripted events in the flown swarm's numbering: sub-swarm s of the
    mission flies as flown_ids.index(s) (the GVR may leave sub-swarms on the ground, the
    clairvoyant plan too), its j-th UAV as that sub-swarm's j-th; events of sub-swarms that do
    not fly are left out."""
    first = np.concatenate([[0], np.cumsum(mission.subswarm_uavs)])
    out = []
    for e in mission.events:
        if e.kind == "lose_subswarm":
            if e.subswarm in flown_ids:
                out.append(replace(e, subswarm=flown_ids.index(e.subswarm)))
            continue
        uavs = []
        for u in e.uavs:
            s = int(np.searchsorted(first, u, side="right") - 1)
            if s in flown_ids:
                members = np.flatnonzero(setup.layout.subswarm == flown_ids.index(s))
                if u - first[s] < len(members):
                    uavs.append(int(members[u - first[s]]))
        if uavs:
            out.append(replace(e, uavs=tuple(uavs)))
    return out


def _remaining(state, monitor, s):
    return [t for t in state["serving"].get(s, []) if t not in monitor.reached]


def _route_ahead(setup, s, tick):
    """(k, 2): the waypoints of sub-swarm s's route still ahead of its reference at `tick`."""
    ref = setup.refs[s, : setup.ref_len[s]]
    k = int(ref[min(tick, len(ref) - 1), m.R_WAYPOINT])
    return setup.routes[s, max(k - 1, 0): setup.route_len[s], :2]


def _crosses(route_xy, threats, revealed):
    """Whether a route passes inside the detect ring of a just revealed threat."""
    for k in revealed:
        t = threats[k]
        if np.any(np.hypot(route_xy[:, 0] - t.x, route_xy[:, 1] - t.y) <= t.detect_radius):
            return True
    return False


def _half_width(setup, s):
    """Farthest slot of sub-swarm s from its centre, m (horizontal)."""
    body = subswarm_body(setup.layout, s)
    centre = 0.5 * (body[:, 0].max() + body[:, 0].min())
    return float(np.hypot(body[:, 0] - centre, body[:, 1]).max())


def _turn_radius(setup, s, cruise):
    f = setup.formation
    body = subswarm_body(setup.layout, s)
    centre = 0.5 * (body[:, 0].max() + body[:, 0].min())
    low, high = f.airspeed_range()
    margin = f.turn_speed_margin()
    kappa, _ = turn_limits(body[:, 0] - centre, body[:, 1], cruise, low + margin, high - margin,
                           math.radians(f.maxBank), f.maxAccel)
    return 1.0 / kappa


def _take_off_plan(mission, surface, grid, settings, vehicle):
    """The router's take-off plan of the targets known at take-off: (serving, routes, sizes, fly_over)."""
    ids = np.flatnonzero(~mission.hidden)
    visible = replace(mission, targets=mission.targets[ids], demand=np.concatenate([[0], mission.demand[1:][ids]]),
                      value=mission.value[ids], hidden=mission.hidden[ids], tot_targets=(), events=[])
    plan, _ = route_mission(visible, surface, grid, settings, vehicle)
    routes, sizes, fly_over = swarm_routes(plan, mission.depot)
    serving = {s: [int(ids[t]) for t in r.target_ids] for s, r in enumerate(plan.routes)}
    return serving, routes, sizes, fly_over


def _clairvoyant_plan(mission, f, paths, cell, subswarms):
    """One plan from the depot for the sub-swarms `subswarms` with every target and threat
    known and each scripted sub-swarm loss foreseen (that sub-swarm serves only what it
    reaches before it, and need not return)."""
    doomed = {e.subswarm: e.at_s for e in mission.events if e.kind == "lose_subswarm" and not math.isnan(e.at_s)}
    fleet = [Fleet(s, (*mission.depot, math.nan), mission.capacity, min(doomed.get(s, math.inf), mission.endurance_s),
                   f.uavSpeed, s not in doomed) for s in subswarms]
    setup = build_swarm(f, [[mission.depot, (mission.depot[0] + 1000.0, mission.depot[1])]] * len(mission.subswarm_uavs),
                        None, mission.subswarm_uavs)
    out = replan(fleet, range(len(mission.targets)), mission.targets, mission.demand[1:], mission.value,
                 np.asarray(mission.depot, float), paths.paths, setup, cell, _turn_radius(setup, 0, f.uavSpeed))
    flying = [s for s in subswarms if out.routes.get(s)]
    serving = {k: out.routes[s] for k, s in enumerate(flying)}
    routes = [out.flown[s][0] for s in flying]
    fly_over = [out.flown[s][1] for s in flying]
    sizes = [mission.subswarm_uavs[s] for s in flying]
    if not flying:
        raise MissionError(f"mission {mission.name}: the clairvoyant plan serves no target ({out.dropped})")
    return serving, routes, sizes, fly_over, flying


def _served(history, ticks, position, alive, subswarm, xy, radius):
    """target -> dict(served, subswarm, tick) on the flown track, by the plans in force."""
    out = {}
    bounds = [t for t, _ in history] + [int(ticks[-1]) + 1]
    for (start, serving), end in zip(history, bounds[1:]):
        rows = (ticks >= start) & (ticks < end)
        for s, targets in serving.items():
            members = subswarm == s
            for t in targets:
                if out.get(t, {}).get("served"):
                    continue
                d = np.hypot(position[rows][:, members, 0] - xy[t, 0], position[rows][:, members, 1] - xy[t, 1])
                hit = np.where(alive[rows][:, members], d, np.inf).min(axis=1) <= radius
                if hit.any():
                    out[t] = dict(served=True, subswarm=int(s), tick=int(ticks[rows][np.argmax(hit)]), reason="")
    return out


def _killzone_steps(monitor, layers, ticks, position, alive, revisions, points, world, reach):
    """UAV-steps inside a revealed threat's kill radius, over a cell it sees, after the first
    revision at or after its reveal: (avoidable, unavoidable). Unavoidable: a point the swarm
    must fly over (the depot, a target) lies within the kill radius plus `reach` (the
    formation's half-width and a cell), so some slot passes inside whatever the route."""
    avoid = unavoidable = 0
    for h in monitor.log:
        if h.kind != "threat_revealed":
            continue
        after = [r["tick"] for r in revisions if r["tick"] >= h.tick]
        if not after:
            continue
        k = h.threat
        threat = layers.threats[k]
        rows = ticks > after[0]
        flat = position[rows][alive[rows]][:, :2]
        count = int(monitor._sees(k, flat, world.altitude_agl, threat.kill_radius).sum()) if len(flat) else 0
        near = np.hypot(points[:, 0] - threat.x, points[:, 1] - threat.y) <= threat.kill_radius + reach
        if near.any():
            unavoidable += count
        else:
            avoid += count
    return avoid, unavoidable
