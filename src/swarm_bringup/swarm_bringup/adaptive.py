"""An adaptive mission flown by the batch engine (no ROS): the take-off plan, the monitor's
events at every checkpoint, the router's re-planning into plan revisions, and what the
mission served. Three policies fly the same mission and the same events:

- `adaptive`: the take-off plan (the router's GVR on triplet costs, the targets and threats
  known at take-off), re-planned in flight whenever a sub-swarm is gone, a target of
  opportunity is found or a pop-up threat reveals itself, and at the first checkpoint when
  the mission has search areas (router.inflight);
- `frozen`: the same take-off plan, never revised (the behaviour before plan revisions);
- `clairvoyant`: the upper reference: a plan made before take-off with every event that can be
  known known (hidden targets and threats, which sub-swarm is lost when), re-planned in flight
  like the adaptive one only for what no plan can know, a sub-swarm shot down to its last UAV
  (attrition draws depend on the track flown).

Value served is counted on the flown track (lock-step: every tick): a target is served when a
flying UAV of a sub-swarm passes within the target radius while a plan in force has that
sub-swarm serve it.
"""
import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from router.consensus_flight import Consensus
from router.inflight import InFlight, KnownSurfaces, avoid_margin, in_kill_reach, mission_layout, turn_radius
from router.mission import MissionError
from router.monitor import Monitor, World, sees
from router.offline import route_mission, swarm_routes
from router.replan import Fleet, TripletPaths, flight_s, replan
from router.retask import DROP_CAPACITY
from uav_agent import model as m
from uav_agent.batch import Checkpoint, checkpoint_steps, run_batch
from uav_agent.swarm import build_swarm

POLICIES = ("adaptive", "frozen", "clairvoyant", "consensus")


@dataclass
class Inputs:
    mission: object            # router.mission.Mission
    layers: object             # terrain_server Layers with every threat (the terrain's, then the mission's)
    hidden_threats: np.ndarray  # (threats,) bool
    formation: object          # uav_agent Formation (NumInitUavs = the mission's UAVs)
    planner: tuple             # (PlannerSettings, VehicleModel, Weights)
    take_off: tuple = None     # the take-off plan, once made (the same for every policy: seeded)
    choice: dict = None        # router.choose other than cost: the candidate plans compared (choice.py)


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
    killzone_uav_steps_escaping: int = 0  # UAVs inside the ring's reach at the revision, on their way out
    triplets_planned: int = 0
    wall_s: float = 0.0
    events: list = field(default_factory=list)
    decisions: tuple = None    # with record_decisions: (take-off SwarmSetup, {tick: Checkpoint}, duration_s)
    consensus: dict = None     # consensus: its auctions and the information check (Consensus.summary())
    history: list = field(default_factory=list)   # (tick, {sub-swarm: targets}) of every allocation in force
    reserves: int = 0          # sub-swarms of the mission the take-off plan left at the depot
    flight_s: float = 0.0      # sim seconds flown, until every UAV was home or lost (or the duration)


def load_inputs(mission_file, terrain_file="config/terrain.yaml", formation_file="config/formation.yaml",
                planner_file="config/planner.yaml", dem=None, formation_overrides=None) -> Inputs:
    """Inputs of a mission file on the terrain of terrain_file (or the DEM `dem`), with the
    terrain's threats and then the mission's own (hidden ones are pop-up threats)."""
    from path_planner.config import load_planner_yaml
    from router.mission import load_mission, mission_threats
    from terrain_server.layers import load_or_compute
    from terrain_server.scenario import build_terrain, load_threats
    from terrain_server.summary import settings_from_yaml
    from uav_agent.formation import load_formation

    settings, cache_dir = settings_from_yaml(terrain_file)
    if dem:
        settings.source = dem
    terrain = build_terrain(settings)
    mission = load_mission(mission_file, terrain.grid) if isinstance(mission_file, str) else mission_file
    threats = load_threats(settings.threats_file, terrain)
    extra = mission_threats(mission, terrain.grid, threats)
    hidden = np.array([t.hidden for t in threats + extra], dtype=bool)
    layers = load_or_compute(terrain, threats + extra, settings.layer_params(), cache_dir)
    for t in np.flatnonzero(~terrain.grid.contains(mission.targets[:, 0], mission.targets[:, 1])):
        raise MissionError(f"mission {mission.name}: targets[{t}] ({mission.targets[t, 0]:.0f}, "
                           f"{mission.targets[t, 1]:.0f}) m is off the map")
    overrides = dict(formation_overrides or {})
    overrides["NumInitUavs"] = int(sum(mission.subswarm_uavs))
    formation = load_formation(formation_file, overrides)
    inputs = Inputs(mission, layers, hidden, formation, load_planner_yaml(planner_file, formation))
    if mission.router.choose != "cost":       # the take-off plan chosen for its odds, as the launcher does
        from .choice import choose_plan
        choice = choose_plan(inputs)
        inputs.mission, inputs.take_off, inputs.choice = choice.mission, choice.take_off, choice.summary()
    return inputs


def take_off(inputs: Inputs, surface_of=None) -> tuple:
    """The mission's take-off plan (serving, routes, sizes, fly_over), the same for every
    policy and every draw of its stochastic parts (seeded): made once, kept in inputs."""
    if inputs.take_off is None:
        mission, layers = inputs.mission, inputs.layers
        settings, vehicle, _ = inputs.planner
        if surface_of is None:
            probe = mission_layout(inputs.formation, mission.subswarm_uavs, mission.depot)
            surface_of = KnownSurfaces(layers, avoid_margin(probe, layers.grid.cell_size))
        inputs.take_off = _take_off_plan(mission, surface_of(np.flatnonzero(~inputs.hidden_threats)), layers.grid,
                                         settings, vehicle, inputs.formation)
    return inputs.take_off


def fly(inputs: Inputs, policy: str, optimistic=False, progress=None, record_decisions=False, risk=True,
        comms=None, full_broadcast=False) -> Flight:
    """Fly the mission with one of POLICIES. record_decisions keeps every checkpoint's
    decision, so that the same flight can be replayed (on agents over the bus, or the graph).
    risk=False: the clairvoyant plans without trimming its routes for the attrition's risk.
    comms (uav_agent.channel.Comms): the consensus's links instead of the mission's;
    full_broadcast: its leads send every round (the plain CBBA it is measured against)."""
    if policy not in POLICIES:
        raise ValueError(f"policy must be one of {POLICIES}, not {policy!r}")
    t0 = time.perf_counter()
    mission, layers, f = inputs.mission, inputs.layers, inputs.formation
    settings, vehicle, _ = inputs.planner
    weights = mission.weights          # the mission's objective, as the router node plans it
    everything = policy == "clairvoyant"
    known = range(len(layers.threats)) if everything else np.flatnonzero(~inputs.hidden_threats)
    grid = layers.grid
    cell = grid.cell_size
    probe = mission_layout(f, mission.subswarm_uavs, mission.depot)
    # the planner's layers per set of known threats: a pop-up's kill ring avoided once known
    # (to the clairvoyant from take-off)
    surface_of = KnownSurfaces(layers, avoid_margin(probe, cell))
    paths = {}

    def paths_of(threats):
        key = KnownSurfaces.key(threats)
        if key not in paths:
            paths[key] = TripletPaths.in_process(surface_of(key), weights, vehicle, settings, mission.router.seed)
        return paths[key]

    depot = np.asarray(mission.depot, dtype=float)
    xy = mission.targets
    serving, routes, sizes, fly_over = take_off(inputs, surface_of)
    flown_ids = list(range(len(routes)))
    dt = f.simTimeInterval
    period = checkpoint_steps(f)
    truth = World(xy, mission.hidden, mission.target_radius_m, mission.adaptive.sensor_range_m, layers.threats,
                  inputs.hidden_threats, layers.threat_masked_agl, grid, layers.params.clearance,
                  mission.adaptive.attrition, mission.adaptive.seed)
    if everything:      # the same sub-swarms take off, with every knowable event known (attrition's odds too)
        odds = Monitor(truth, period, dt)
        survival = (lambda track: odds.survival_along(track, known)) if mission.adaptive.attrition and risk else None
        serving, routes, sizes, fly_over, flown_ids = _clairvoyant_plan(mission, f, paths_of(known), cell, flown_ids,
                                                                        probe, survival)
    setup = build_swarm(f, routes, (layers.elevation.astype(np.float64), grid), sizes, fly_over)
    for s in range(len(sizes)):
        end_s = flight_s(setup, Fleet(s, (*mission.depot, math.nan), 0, math.inf, setup.timing.cruise[s]),
                         routes[s], fly_over[s])
        if end_s > mission.endurance_s:
            raise MissionError(f"mission {mission.name}: sub-swarm {s}'s route takes {end_s:.0f} s, more than "
                               f"vehicles.endurance_s {mission.endurance_s:.0f} s")
    world = replace(truth, events=_flown_events(mission, flown_ids, setup),
                    # the clairvoyant knows every target: nothing to search for
                    search_areas=mission.search_areas[:0] if everything else mission.search_areas)
    monitor = Monitor(world, period, dt)
    if everything:
        monitor.known_targets = set(range(len(xy)))
        monitor.known_threats = set(range(len(layers.threats)))
    say = (lambda text: progress(f"{policy}: {text}")) if progress else None
    common = dict(replanning=policy != "frozen" and mission.adaptive.replan, progress=say,
                  exposure_for=surface_of.exposure, avoid_margin_m=surface_of.margin_m)
    if policy == "consensus":
        inflight = Consensus(mission, monitor, serving, lambda known: paths_of(known).paths, cell,
                             comms or mission.comms, layers.elevation, grid, full_broadcast=full_broadcast, **common)
    else:
        inflight = InFlight(mission, monitor, serving, lambda known: paths_of(known).paths, cell, **common)

    def checkpoint(tick, states, flying, now_setup):
        decision = inflight.decide(tick, flying, now_setup)
        return Checkpoint(decision.lost, decision.revision)

    duration = mission.duration_s
    decisions = {}

    def recorded(tick, states, flying, now_setup):
        decisions[tick] = checkpoint(tick, states, flying, now_setup)
        return decisions[tick]
    result = run_batch(setup, duration, optimistic=optimistic, checkpoint=recorded)
    ticks, position, _, alive, _ = result.track.arrays()
    history, revisions, dropped, lost_by = inflight.history, inflight.revisions, inflight.dropped, inflight.lost_by
    targets = _served(history, ticks, position, alive, result.setup.layout.subswarm, xy, mission.target_radius_m)
    for t in range(len(xy)):
        entry = targets.setdefault(t, dict(served=False, subswarm=-1, reason="", servers=[]))
        if not entry["served"]:
            entry["reason"] = dropped.get(t) or ("never found" if t not in monitor.known_targets else
                                                 "not reached" if any(t in sv.get(s, []) for _, sv in history
                                                                      for s in sv) else DROP_CAPACITY)
    value = float(sum(mission.value[t] for t, e in targets.items() if e["served"]))
    statuses = result.states[:, m.STATUS]
    reach = surface_of.margin_m         # the formation's half-width and a cell, as the plan avoids the ring
    reveals = [(h.threat, h.tick) for h in monitor.log if h.kind == "threat_revealed"]
    avoid, unavoidable, escaping = killzone_steps(reveals, [r["tick"] for r in revisions], layers, ticks, position,
                                                  alive, np.vstack([depot[None, :], xy]), reach)
    return Flight(policy, value, float(mission.value.sum()), targets, revisions, lost_by,
                  int(np.sum(statuses == m.STATUS_FINISHED)), setup.num_uavs, avoid, unavoidable, escaping,
                  sum(p.solved for p in paths.values()), time.perf_counter() - t0,
                  [h.__dict__ for h in monitor.log], (setup, decisions, duration) if record_decisions else None,
                  inflight.summary() if policy == "consensus" else None, history,
                  len(mission.subswarm_uavs) - len(setup.route_len), float(ticks[-1]) * dt)


def conflicts_in_force(flight):
    """(tick, target) pairs two live sub-swarms were to serve under an allocation in force
    (the target still open then), counted on the flight's record: its allocations in force,
    the reach log, the sub-swarms gone at each."""
    reached = {e["target"]: e["tick"] for e in flight.events if e["kind"] == "reached"}
    gone_at = (flight.consensus or {}).get("gone_at", {})
    out = []
    for tick, serving in flight.history:
        owners = {}
        for s, targets in serving.items():
            if s in gone_at.get(tick, ()):
                continue
            for t in targets:
                if reached.get(t, math.inf) > tick:
                    owners.setdefault(t, set()).add(s)
        out += [(tick, t) for t, who in sorted(owners.items()) if len(who) > 1]
    return out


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


def _take_off_plan(mission, surface, grid, settings, vehicle, formation):
    """The router's take-off plan of the targets known at take-off: (serving, routes, sizes, fly_over)."""
    visible, ids = mission.take_off()
    plan, _ = route_mission(visible, surface, grid, settings, vehicle, formation)
    routes, sizes, fly_over = swarm_routes(plan, mission.depot)
    serving = {s: [int(ids[t]) for t in r.target_ids] for s, r in enumerate(plan.routes)}
    return serving, routes, sizes, fly_over


def _clairvoyant_plan(mission, f, paths, cell, subswarms, layout_setup, survival=None):
    """One plan from the depot for the sub-swarms `subswarms` with every target and threat
    known and each scripted sub-swarm loss foreseen (that sub-swarm serves only what it
    reaches before it, and need not return). layout_setup: a SwarmSetup of every sub-swarm of
    the mission (its layout gives each one's slots); survival: replan's attrition odds."""
    doomed = {e.subswarm: e.at_s for e in mission.events if e.kind == "lose_subswarm" and not math.isnan(e.at_s)}
    fleet = [Fleet(s, (*mission.depot, math.nan), mission.capacity, min(doomed.get(s, math.inf), mission.endurance_s),
                   f.uavSpeed, s not in doomed, uavs=mission.subswarm_uavs[s]) for s in subswarms]
    out = replan(fleet, range(len(mission.targets)), mission.targets, mission.demand[1:], mission.value,
                 np.asarray(mission.depot, float), paths.paths, layout_setup, cell,
                 turn_radius(layout_setup, 0, f.uavSpeed), survival=survival)
    flying = [s for s in subswarms if out.routes.get(s)]
    serving = {k: out.routes[s] for k, s in enumerate(flying)}
    routes = [out.flown[s][0] for s in flying]
    fly_over = [out.flown[s][1] for s in flying]
    sizes = [mission.subswarm_uavs[s] for s in flying]
    if not flying:
        raise MissionError(f"mission {mission.name}: the clairvoyant plan serves no target ({out.dropped})")
    return serving, routes, sizes, fly_over, flying


def _served(history, ticks, position, alive, subswarm, xy, radius):
    """target -> dict(served, subswarm, tick, servers) on the flown track, by the plans in
    force: served by the first sub-swarm that passed it while a plan in force had it serve
    it; servers: every sub-swarm that did (two: a target served twice)."""
    out = {}
    bounds = [t for t, _ in history] + [int(ticks[-1]) + 1]
    for (start, serving), end in zip(history, bounds[1:]):
        rows = (ticks >= start) & (ticks < end)
        for s, targets in serving.items():
            members = subswarm == s
            for t in targets:
                d = np.hypot(position[rows][:, members, 0] - xy[t, 0], position[rows][:, members, 1] - xy[t, 1])
                hit = np.where(alive[rows][:, members], d, np.inf).min(axis=1) <= radius
                if not hit.any():
                    continue
                tick = int(ticks[rows][np.argmax(hit)])
                entry = out.setdefault(t, dict(served=True, subswarm=int(s), tick=tick, reason="", servers=[]))
                if tick < entry["tick"]:
                    entry.update(subswarm=int(s), tick=tick)
                if int(s) not in entry["servers"]:
                    entry["servers"].append(int(s))
    return out


def killzone_steps(reveals, revision_ticks, layers, ticks, position, alive, points, reach):
    """UAV-steps inside a revealed threat's kill radius, over a cell it sees at the layers'
    clearance, after the first revision at or after its reveal: (avoidable, unavoidable,
    escaping). reveals: [(threat index in layers.threats, tick)]; ticks (T,), position
    (T, n, 2+), alive (T, n): the flown track (the batch's, or a bag's). Unavoidable: a point
    the swarm must fly over (the depot, a target) lies within the kill radius plus `reach`
    (the formation's half-width and a cell, as far as the plan keeps out of the ring), so
    some slot passes inside whatever the route. Escaping: a UAV already within that reach
    at the revision (a threat seen first from inside its kill zone) until it first is beyond
    it; its later steps inside count as avoidable."""
    avoid = unavoidable = escaping = 0
    for k, tick in reveals:
        after = [t for t in revision_ticks if t >= tick]
        if not after:
            continue
        threat = layers.threats[k]
        rows = np.flatnonzero(ticks > after[0])
        if not len(rows):
            continue
        xy = position[rows][..., :2]
        seen = sees(threat, layers.threat_masked_agl[k], layers.grid, xy.reshape(-1, 2), layers.params.clearance,
                    threat.kill_radius).reshape(xy.shape[:2]) & alive[rows]
        beyond = np.hypot(xy[..., 0] - threat.x, xy[..., 1] - threat.y) > threat.kill_radius + reach
        # a UAV escapes until its first step beyond the reach (cumulative: once out, it is out;
        # one not out yet has been within the reach since the revision)
        out = np.cumsum(beyond, axis=0) > 0
        escape = int((seen & ~out).sum())
        escaping += escape
        if in_kill_reach(threat, points, reach).any():
            unavoidable += int(seen.sum()) - escape
        else:
            avoid += int(seen.sum()) - escape
    return avoid, unavoidable, escaping


def replay(recording, terrain, optimistic=False):
    """The batch engine flying a recorded graph run's take-off plan with the revisions and
    the checkpoint verdicts (losses) the bag holds, at their ticks (report.Recording;
    terrain: (elevation as the agents had it, Grid)). Graph equals batch when their tracks
    agree."""
    from uav_agent.ros_io import revision_from_plan, routes_from_plan

    from .report import recorded_formation
    formation = recorded_formation(recording)
    routes, sizes, fly_over, timing = routes_from_plan(recording.plan)
    setup = build_swarm(formation, routes, terrain, sizes, fly_over, timing)
    verdicts = {int(c.tick): [int(u) for u in c.lost_uavs] for c in recording.checkpoints}
    revisions = {int(r.in_force_tick): revision_from_plan(r) for r in recording.revisions}
    duration = (int(recording.ticks.max()) + 1) * formation.simTimeInterval if len(recording.ticks) else 0.0

    def checkpoint(tick, states, flying, now_setup):
        return Checkpoint(verdicts.get(tick, []), revisions.get(tick))
    return run_batch(setup, duration, optimistic=optimistic, checkpoint=checkpoint)


def graph_deviation(recording, batch):
    """(largest distance (m, any axis) between the bag's states and the batch track, states
    compared, states missing): at every tick of the batch track, over the UAVs flying in the
    batch; a state the bag lacks at the latest epoch (recorder's states_never_recorded) is
    counted missing, not compared."""
    index = {int(t): i for i, t in enumerate(recording.ticks)}
    worst, compared, missing = 0.0, 0, 0
    for tick, position, alive in zip(batch.track.ticks, batch.track.position, batch.track.alive):
        i = index.get(int(tick))
        if i is None:
            missing += int(alive.sum())
            continue
        ok = recording.recorded[i][alive]
        got = recording.position[i][alive][ok]
        worst = max(worst, float(np.abs(got - position[alive][ok]).max(initial=0.0)))
        compared += int(ok.sum())
        missing += int((~ok).sum())
    return worst, compared, missing


def graph_against_batch(bag_path, dem=None, terrain_file="config/terrain.yaml"):
    """A graph run's bag replayed by the batch engine with the bag's revisions and losses on
    the terrain the agents had (terrain_file's, or the DEM `dem`): (Recording, the batch's
    result, the largest graph-batch deviation (m), states compared, states missing)."""
    from terrain_server.scenario import build_terrain
    from terrain_server.summary import settings_from_yaml

    from .report import Recording
    recording = Recording(bag_path)
    settings, _ = settings_from_yaml(terrain_file)
    if dem:
        settings.source = dem
    ground = build_terrain(settings)
    # the agents' elevation: the terrain server's (float32 on the wire)
    batch = replay(recording, (ground.elevation.astype(np.float32).astype(np.float64), ground.grid), optimistic=True)
    return (recording, batch, *graph_deviation(recording, batch))

