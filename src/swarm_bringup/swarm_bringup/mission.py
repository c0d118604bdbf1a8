"""mission: plan, simulate, record and report a whole mission, one OS process per node.

Starts, on a leased ROS domain with discovery on loopback: the recorder, the terrain server
and N planners at once, the router, then K agent hosts and the sim clock (the executables
`ros2 run` starts), each waited for by its topics and services; the agents take the router's latched
MissionPlan; the simulation runs to its end; every process is stopped by PID (SIGINT, then
SIGTERM); the report is written from the bag. Exit status: 0 when every target was reached
and no UAV lost (result SUCCESS), 3 when the mission flew but its result is INCOMPLETE, 1 with
the failing node's log if any node fails. --chaos SEED injects faults into the run itself
(chaos.py).
  mission config/missions/default.yaml [--planners 2] [--hosts 2] [--terrain DEM] [--chaos SEED]"""
import argparse
import json
import os
import signal
import sys
import time
from dataclasses import dataclass

import yaml

from swarm_contracts import names
from swarm_contracts.exits import EXIT_FAILED, EXIT_INCOMPLETE, EXIT_INTERRUPTED, EXIT_OK
from swarm_contracts.schedules import SCHEDULES
from swarm_contracts.status import BAG_CLOSED, HOST_DONE, READY, SIMULATION_ENDED
from swarm_processes import (
    CRASH_SAFE_PROFILE,
    MIDDLEWARE_MARK,
    MIDDLEWARES,
    MiddlewareError,
    crash_safe_env,
    default_middleware,
    enclave_args,
    executable,
    isolated_ros_env,
    lease_domain,
    release_domain,
    run_again_on,
    runs_on,
)

from .chaos import DEFAULT_FAULTS, FAULTS, ChaosError, chaos_plan
from .graph import Graph, agent_host_args, clock_args, plan_host_slices, record_history_depth
from .outcome import result_line, succeeded

TERRAIN_WAIT_S = 600.0       # the terrain server's start (layers computed unless cached)
POOL_WAIT_S = 300.0          # then the planners' (terrain fetched, kernels loaded)
STATUS_WAIT_S = 15.0         # a process that exited: its last status still on its way to this launcher


class MissionFailed(RuntimeError):
    pass


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mission_file", nargs="?", default="config/missions/default.yaml")
    parser.add_argument("--planners", type=int, default=2, help="planner processes in the pool")
    parser.add_argument("--hosts", type=int, default=2, help="agent host processes")
    parser.add_argument("--terrain", default="", help="a DEM (DTED, SRTM .hgt, GeoTIFF) instead of the synthetic terrain")
    parser.add_argument("--terrain-config", default="config/terrain.yaml")
    parser.add_argument("--planner-config", default="config/planner.yaml")
    parser.add_argument("--formation", default="config/formation.yaml")
    parser.add_argument("--fastdds-profile", default="config/fastdds/mission.xml",
                        help="Fast DDS timing for every process (unless FASTRTPS_DEFAULT_PROFILES_FILE is set; '' for none)")
    parser.add_argument("--bags", default="bags", help="directory for the mission's bag")
    parser.add_argument("--log-dir", default="", help="node logs (default log/mission/<bag name>)")
    parser.add_argument("--schedule", choices=SCHEDULES, help="sim clock schedule (default: the mission's, else warp)")
    parser.add_argument("--duration", type=float, help="simulated seconds at most (default: the mission's)")
    parser.add_argument("--no-report", action="store_true")
    parser.add_argument("--no-export", action="store_true", help="no GeoJSON/KML/QGC/MAVLink exports beside the bag")
    parser.add_argument("--timeout", type=float, default=1800.0, help="wall seconds for the whole mission")
    parser.add_argument("--crash-safe", action="store_true",
                        help="Fast DDS over UDP on loopback, no shared memory, so that a process that dies cannot stall "
                             "the others (config/fastdds/crash_safe.xml; slower); always on with --chaos")
    parser.add_argument("--rmw", choices=MIDDLEWARES,
                        help="the middleware of every process (default cyclonedds, built by make setup; "
                             "fastdds where it is not installed)")
    parser.add_argument("--secure", action="store_true",
                        help="DDS Security, enforced, on Cyclone DDS: every process in its enclave of --keystore")
    parser.add_argument("--keystore", default="keystore",
                        help="with --secure: the keystore (made for this mission's graph when it does not exist)")
    parser.add_argument("--domain-id", type=int, metavar="ID",
                        help="the ROS_DOMAIN_ID of the graph (default: one no other graph here holds)")
    parser.add_argument("--chaos", type=int, metavar="SEED", help="inject faults into the mission, chosen by SEED")
    parser.add_argument("--chaos-faults", default=",".join(DEFAULT_FAULTS),
                        help=f"which of {','.join(FAULTS)} (default: {','.join(DEFAULT_FAULTS)})")
    return parser.parse_args(argv)


def planning_terrain(args):
    """The terrain the terrain server will plan on (its settings file, --terrain): the grid
    a mission's lat/lon positions are placed on, and its threats."""
    from terrain_server.errors import TerrainInputError
    from terrain_server.scenario import build_terrain, load_threats
    from terrain_server.summary import settings_from_yaml
    try:
        settings, _ = settings_from_yaml(args.terrain_config)
        if args.terrain:
            settings.source = os.path.abspath(args.terrain)
        terrain = build_terrain(settings)
        return terrain, load_threats(settings.threats_file, terrain), settings.threats_file
    except TerrainInputError as exc:
        raise MissionFailed(f"terrain: {exc}") from None


def read_mission(path, grid=None):
    """The mission file, read once and checked section by section by the router's own loader,
    on the planning grid."""
    from router.mission import MissionError, load_mission
    try:
        return load_mission(path, grid)
    except MissionError as exc:
        raise MissionFailed(str(exc)) from None


def _recording_states(node, num_uavs) -> bool:
    """Whether the recorder has subscribed to the state topic of every UAV."""
    return all(any(i.node_name == names.RECORDER for i in node.get_subscriptions_info_by_topic(names.state_topic(u)))
               for u in range(num_uavs))


def merged_formation_file(base, overrides, path) -> str:
    """Write `base` (a ros__parameters file) with `overrides` applied to `path`."""
    with open(base) as handle:
        doc = yaml.safe_load(handle) or {}
    section = doc.setdefault("/**", {}).setdefault("ros__parameters", {})
    section.update(overrides)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as handle:
        yaml.safe_dump(doc, handle, sort_keys=False)
    return os.path.abspath(path)


def _with_fastdds_profile(env, args, chaos):
    """`env` with the Fast DDS profile the options ask for (crash-safe with --chaos)."""
    profile = env.get("FASTRTPS_DEFAULT_PROFILES_FILE")
    if (args.crash_safe or chaos is not None) and not profile:
        env = crash_safe_env(env)                     # chaos SIGKILLs processes: no shared memory
        if not os.path.isfile(env["FASTRTPS_DEFAULT_PROFILES_FILE"]):
            raise MissionFailed(f"--crash-safe needs {CRASH_SAFE_PROFILE} under the current directory "
                                "(run from the project root)")
        print(f"mission: crash-safe: Fast DDS over UDP on loopback only, no shared memory ({CRASH_SAFE_PROFILE})", flush=True)
    elif args.fastdds_profile and not profile:
        if not os.path.isfile(args.fastdds_profile):
            raise MissionFailed(f"--fastdds-profile {args.fastdds_profile}: no such file")
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = os.path.abspath(args.fastdds_profile)
    return env


def graph_env(args, chaos):
    """The environment of every process of the mission (and of this launcher's own node): a
    leased ROS domain, discovery on loopback, the Fast DDS profile."""
    env = isolated_ros_env(lease_domain(args.domain_id) if args.domain_id is not None else None)
    try:
        if args.rmw == "fastdds":
            env = _with_fastdds_profile(env, args, chaos)
    except MissionFailed:
        release_domain(env)
        raise
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE") + (
        ("FASTRTPS_DEFAULT_PROFILES_FILE",) if "FASTRTPS_DEFAULT_PROFILES_FILE" in env else ())})
    return env


def mission_threats_file(mission, terrain, terrain_threats, base_file, path):
    """The terrain server's threats file for this mission: the terrain's threats and the
    mission's own (hidden ones marked: pop-up threats the terrain server serves in no layer
    at take-off), written to `path`; the terrain's file when the mission has none."""
    from router.mission import MissionError, mission_threats
    if not mission.threats:
        return base_file
    try:
        own = mission_threats(mission, terrain.grid, terrain_threats)
    except MissionError as exc:
        raise MissionFailed(f"{exc} ({base_file})") from None
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as handle:
        yaml.safe_dump({"threats": [t.as_dict() for t in terrain_threats + own]}, handle, sort_keys=False)
    return os.path.abspath(path)


def _choose_plan(args, mission, log_dir):
    """router.choose: the candidate take-off plans flown by the batch engine on the mission's
    draws (swarm_bringup.choice), the chosen one's mission written to log_dir and given to
    every node instead of the file (args.mission_file). (that mission, the comparison)."""
    import yaml

    from router.mission import MissionError, load_mission_doc

    from .adaptive import load_inputs
    from .choice import chosen_doc
    print(f"mission: router.choose {mission.router.choose}: flying the candidate take-off plans "
          f"({mission.router.choose_draws} draws each)", flush=True)
    t0 = time.monotonic()
    try:
        inputs = load_inputs(args.mission_file, args.terrain_config, args.formation, args.planner_config,
                             dem=args.terrain or None, formation_overrides=mission.formation)
    except MissionError as exc:
        raise MissionFailed(str(exc)) from None
    for row in inputs.choice["candidates"]:
        print(f"mission: choice: risk weights x {row['scale']:g}: value served mean {row['value_mean']:g}, "
              f"score {row['score']:g}", flush=True)
    scale = inputs.choice["chosen_scale"]
    doc = chosen_doc(load_mission_doc(args.mission_file), inputs.mission)
    os.makedirs(log_dir, exist_ok=True)
    path = os.path.join(log_dir, "mission_chosen.yaml")
    with open(path, "w") as handle:
        yaml.safe_dump(doc, handle, sort_keys=False)
    print(f"mission: chose the plan of risk weights x {scale:g} in {time.monotonic() - t0:.1f} s: {path}", flush=True)
    args.mission_file = path
    return read_mission(path, inputs.layers.grid), dict(inputs.choice, mission_file=path)


def run_mission(args):
    terrain, terrain_threats, threats_file = planning_terrain(args)
    mission = read_mission(args.mission_file, terrain.grid)
    chaos = None
    if args.chaos is not None:
        try:
            chaos = chaos_plan(args.chaos, args.planners, args.hosts, [f for f in args.chaos_faults.split(",") if f],
                               consensus=mission.adaptive.allocation == "consensus")
        except ChaosError as exc:
            raise MissionFailed(str(exc)) from None
    num_uavs = sum(mission.subswarm_uavs)
    schedule = args.schedule or mission.simulation.schedule
    duration = args.duration or mission.simulation.duration_s
    stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime())
    bag_name = f"{stamp}_{mission.name}"
    log_dir = args.log_dir or os.path.join("log", "mission", bag_name)
    choice = None
    if mission.router.choose != "cost":
        mission, choice = _choose_plan(args, mission, log_dir)
    threats_file = mission_threats_file(mission, terrain, terrain_threats, threats_file,
                                        os.path.join(log_dir, "threats.yaml"))
    env = graph_env(args, chaos)
    print(f"mission: '{mission.name}', {len(mission.targets)} targets, {num_uavs} UAVs; "
          f"ROS_DOMAIN_ID={env['ROS_DOMAIN_ID']}, discovery on loopback; logs in {log_dir}", flush=True)
    graph = Graph(env, log_dir, args.timeout, error=MissionFailed, say=lambda text: print(f"mission: {text}", flush=True))
    stages = {"ros_domain_id": int(env["ROS_DOMAIN_ID"])}
    if choice is not None:
        stages["choice"] = choice
    t0 = time.monotonic()
    import rclpy
    rclpy.init(args=["--ros-args", *enclave_args(env, names.LAUNCHER)])
    run, stopped = None, None
    try:
        graph.node = rclpy.create_node(names.LAUNCHER)
        setup = MissionSetup(args, mission, chaos, bag_name, schedule, duration, threats_file)
        run = MissionRun(graph, setup, stages, t0)
        try:
            bag_path = run.run()
        except (MissionFailed, KeyboardInterrupt) as exc:
            stopped = exc
            run.abort(str(exc).splitlines()[0] if isinstance(exc, MissionFailed) else "interrupted (Ctrl-C or SIGTERM)")
        # the report's predicted against flown, on the planner's layers
        fidelity = (run.surface, mission.weights) if run.surface is not None else None
    finally:
        if graph.node is not None:
            graph.node.destroy_node()
        rclpy.try_shutdown()
        graph.stop_all()
        release_domain(env)           # every process stopped: the domain is free for the next graph
    if stopped is not None:
        _tell_stopped_bag(run.bag_said())
        raise stopped
    stages["total_s"] = round(time.monotonic() - t0, 1)
    if chaos is not None:
        stages["chaos"] = dict(seed=args.chaos, injected=chaos.injected)
    with open(os.path.join(bag_path, "stages.json"), "w") as handle:
        json.dump(stages, handle, indent=1)
    print(f"mission: bag {bag_path}", flush=True)
    from .foxglove_layout import write_mission_layout
    layout = write_mission_layout(bag_path, mission.depot, terrain.grid.width, terrain.grid.height)
    print(f"mission: Foxglove layout {layout} (the 3-D view on this mission's depot)", flush=True)
    from .report import Recording
    recording = None if args.no_report and args.no_export else Recording(bag_path)   # read once, for both
    if not args.no_report:
        from .report import write_report
        t = time.monotonic()
        page = write_report(bag_path, recording, fidelity)
        print(f"mission: report {page} ({time.monotonic() - t:.1f} s)", flush=True)
    if not args.no_export:
        from .export_bag import ExportError, export_bag
        try:
            files = export_bag(bag_path, recording=recording)
            print(f"mission: exports: {len(files)} files in {os.path.join(bag_path, 'export')} "
                  "(GeoJSON, KML, QGroundControl .plan, MAVLink waypoints)", flush=True)
        except ExportError as exc:
            print(f"mission: exports: none ({exc})", flush=True)
    print(f"mission: done in {time.monotonic() - t0:.1f} s: " + json.dumps(stages), flush=True)
    from .report import read_result
    result = read_result(bag_path)
    print("mission: result: " + (result_line(result) if result else "none recorded (no plan or no tick in the bag)"),
          flush=True)
    return EXIT_OK if result and succeeded(result) else EXIT_INCOMPLETE


@dataclass
class MissionSetup:
    """What a mission run is given: the options and the mission."""
    args: argparse.Namespace
    mission: object                  # router.mission.Mission
    chaos: object                    # chaos.Chaos or None
    bag_name: str
    schedule: str
    duration: float
    threats_file: str                # the terrain server's threats (the terrain's and the mission's)


class MissionRun:
    """One mission through the graph, stage by stage: start the planning graph, wait for the
    plan, fly it, close the bag. Each stage waits for what the next needs, by topics,
    services and the processes' status messages (sim_clock/status.py)."""

    def __init__(self, graph, setup: MissionSetup, stages: dict, t0: float):
        from swarm_contracts.qos import ANNOUNCE_QOS, LATCHED_QOS
        from swarm_contracts.status import StatusBoard
        from swarm_msgs.msg import MissionPlan, PlannerAnnounce
        self.graph, self.setup, self.stages, self.t0 = graph, setup, stages, t0
        self.announced = {}
        self.plans = []
        self.surface = None                           # the planner's layers (path_planner Surface)
        self.board = StatusBoard(graph.node)          # what the processes say they did
        graph.node.create_subscription(PlannerAnnounce, names.ANNOUNCE,
                                       lambda m: self.announced.__setitem__(m.name, m), ANNOUNCE_QOS)
        graph.node.create_subscription(MissionPlan, names.PLAN, self.plans.append, LATCHED_QOS)
        # One formation file for every node and the bag: config/formation.yaml with the
        # mission's simulation.formation overrides (the report rebuilds the slots from it).
        self.formation_file = merged_formation_file(setup.args.formation, setup.mission.formation,
                                                    os.path.join(graph.log_dir, "formation.yaml"))
        # in flight, the router re-tasks the swarm at the clock's checkpoints: for a mission with
        # targets of opportunity or scripted events, an `adaptive:` section, or faults injected
        self.in_flight = (bool(setup.mission.in_flight_features()) or setup.mission.has_adaptive_section
                          or setup.chaos is not None)
        # who judges the checkpoints: the router (central), or the world node with the leads'
        # consensus, the router then needed only until take-off
        self.consensus = setup.mission.adaptive.allocation == "consensus"

    def abort(self, reason):
        """Tell the graph (the recorder: the result it writes says so) that the mission stops
        before its end, and why; then the launcher stops every process."""
        from swarm_contracts.status import ABORTING, StatusWriter
        StatusWriter(self.graph.node).send(ABORTING, deliver_s=2.0, reason=reason)

    def bag_said(self):
        """The recorder's bag as it said at start (None before it said so)."""
        ready = self.board.get(names.RECORDER, READY)
        return ready["bag"] if ready else None

    def run(self) -> str:
        """The whole mission; returns the bag's path."""
        self.start_planning_graph()
        plan = self.wait_for_plan()
        self.fly(plan)
        return self.close_bag()

    def _waited(self, key, what):
        self.stages[key] = round(time.monotonic() - self.t0, 1)
        print(f"mission: {what} after {self.stages[key]} s", flush=True)

    def start_planning_graph(self):
        """The recorder, the terrain server and the planners at once (each planner waits for
        the terrain server itself); the router once the recorder records, so that the bag has
        the pool's announcements from the first."""
        graph, s = self.graph, self.setup
        args, mission = s.args, s.mission
        self.recorder = graph.start("swarm_bringup", names.RECORDER, [
            "--ros-args", "-p", f"output_dir:={os.path.abspath(args.bags)}", "-p", f"bag_name:={s.bag_name}",
            "-p", f"mission_name:={mission.name}", "-p", f"formation_file:={self.formation_file}"])
        self.terrain_args = ["--ros-args", "--params-file", args.terrain_config]
        if args.terrain:
            self.terrain_args += ["-p", f"terrain_source:={os.path.abspath(args.terrain)}"]
        if mission.threats:
            self.terrain_args += ["-p", f"threats_file:={s.threats_file}"]
        graph.start(names.TERRAIN_SERVER, names.TERRAIN_SERVER, self.terrain_args)
        terrain_wait = ["-p", f"terrain_timeout:={TERRAIN_WAIT_S}"]      # a real DEM's layers can take minutes
        for i in range(args.planners):
            # the planner's vehicle is the formation's (its speed and bank): the mission's merged file
            graph.start("path_planner", names.PLANNER, ["--ros-args", "--params-file", args.planner_config,
                                                        "--params-file", self.formation_file,
                                                    "-r", f"__node:={names.planner_name(i)}"] + terrain_wait,
                        name=names.planner_name(i))
        graph.spin_until(lambda: self.board.get(names.RECORDER, READY), names.RECORDER, 120.0,
                         proc=self.recorder)
        router_args = ["--ros-args", "-p", f"mission_file:={os.path.abspath(args.mission_file)}",
                       "-p", f"min_planners:={args.planners}", "-p", f"planner_wait:={TERRAIN_WAIT_S + POOL_WAIT_S}",
                       "-p", f"terrain_timeout:={TERRAIN_WAIT_S}", "-p", f"formation_file:={self.formation_file}"]
        if self.in_flight and not self.consensus:
            router_args += ["-p", "in_flight:=true"]
        if s.chaos is not None:       # a cold cache: the pool must plan, so that a planner dies mid-plan
            router_args += ["-p", f"triplet_cache_dir:={os.path.abspath(os.path.join(graph.log_dir, 'triplets'))}"]
        graph.start(names.ROUTER, names.ROUTER, router_args)

    def wait_for_plan(self):
        """The terrain server's service, the pool's announcements, then the router's plan
        (the planning faults injected meanwhile, on progress)."""
        from swarm_msgs.srv import GetTerrain
        graph, s = self.graph, self.setup
        client = graph.node.create_client(GetTerrain, names.GET_TERRAIN)
        graph.spin_until(client.service_is_ready, names.TERRAIN_SERVER, TERRAIN_WAIT_S)
        self._waited("terrain_s", "terrain ready")
        from path_planner.problem import PlanningError
        from path_planner.ros_convert import surface_from_response
        from terrain_server.client import fetch_terrain
        from terrain_server.errors import TerrainInputError
        try:        # the planner's layers, on which the report measures the flown tracks against the plan
            self.surface = surface_from_response(fetch_terrain(graph.node, names.GET_TERRAIN,
                                                               TERRAIN_WAIT_S))
        except (TerrainInputError, PlanningError) as exc:
            raise MissionFailed(f"terrain_server: {exc}") from None
        graph.spin_until(lambda: len(self.announced) >= s.args.planners, "planner pool", POOL_WAIT_S)
        t_plan = time.monotonic()
        self._waited("pool_s", f"{s.args.planners} planner(s) ready")

        def planned():
            if s.chaos is not None:
                _chaos_while_planning(graph, s.chaos, self.terrain_args, self.announced)
            return bool(self.plans)
        graph.spin_until(planned, "router (mission plan)", s.args.timeout)
        plan = self.plans[-1]
        self.stages["planning_s"] = round(time.monotonic() - t_plan, 1)
        # the router's figures (its pool's dispatch counts), as it says once its plan is out
        graph.spin_until(lambda: self.board.get(names.ROUTER, READY) is not None, "router (ready)", 30.0)
        self.stages["router"] = self.board.get(names.ROUTER, READY)
        print(f"mission: plan ready after {self.stages['planning_s']} s: {len(plan.routes)} routes, cost "
              f"{plan.total_cost:.0f}, risk {plan.total_risk:.1f}, cache hit rate {plan.cache_hit_rate:.2f}",
              flush=True)
        return plan

    def fly(self, plan):
        """The agent hosts, then the clock once the recorder takes every UAV's states; until
        the clock ends (the host fault injected meanwhile, on its tick)."""

        graph, s = self.graph, self.setup
        chaos = s.chaos
        num_uavs = sum(r.num_uavs for r in plan.routes)
        t_sim = time.monotonic()
        common = ["--ros-args", "--params-file", self.formation_file]
        hosts = []
        from uav_agent.formation import load_formation
        step_s = load_formation(self.formation_file).simTimeInterval
        history = ["-p", f"history_depth:={record_history_depth(s.duration, step_s)}"]   # the recorder misses none
        for k, first, count in plan_host_slices(sum(s.mission.subswarm_uavs), num_uavs, s.args.hosts):
            hosts.append(graph.start("uav_agent", "agent_host", agent_host_args(common, k, first, count, history),
                                     name=names.agent_host_name(k)))
        if self.in_flight and self.consensus:
            self.start_world(plan)
        # The clock starts only once the recorder takes every UAV's states: a run of a few
        # seconds would otherwise be over, and its early states beyond the writers' history,
        # before the recorder's discovery had subscribed (the agents' ready acks are latched).
        graph.spin_until(lambda: _recording_states(graph.node, num_uavs), "recorder (subscribing to every UAV's state)",
                         120.0, allowed_exits=())
        ticks = []
        host_fault = chaos is not None and chaos.host is not None
        router_fault = chaos is not None and chaos.router_at_tick is not None
        if host_fault or router_fault:
            from swarm_contracts.qos import TICK_QOS
            from swarm_msgs.msg import Tick
            graph.node.create_subscription(Tick, names.TICK, lambda m: ticks.append(m.tick), TICK_QOS)
        # every tick reader matched before the first tick: each agent host, the recorder (a short
        # run could otherwise end before the recorder heard of the clock), this launcher's own
        readers = len(hosts) + 1 + (1 if host_fault or router_fault else 0)
        clock = graph.start(names.SIM_CLOCK, names.SIM_CLOCK, clock_args(common, num_uavs, s.duration, s.schedule, [
            "-p", f"min_tick_readers:={readers}", "-p", f"checkpoints:={'true' if self.in_flight else 'false'}"]))
        self.finished = [clock] + hosts + [self.recorder]

        def flown():
            if host_fault and ticks and not chaos.done("host") and ticks[-1] >= chaos.host_at_tick \
                    and chaos.host < len(hosts):
                graph.kill(hosts[chaos.host], f"at tick {ticks[-1]}")
                chaos.injected.append(dict(fault="host", host=hosts[chaos.host].name, tick=ticks[-1]))
            if router_fault and ticks and not chaos.done("router") and ticks[-1] >= chaos.router_at_tick:
                router = next(p for p in graph.procs if p.name == names.ROUTER)
                graph.kill(router, f"at tick {ticks[-1]}, after take-off")
                chaos.injected.append(dict(fault="router", tick=ticks[-1]))
            return not clock.alive()
        graph.spin_until(flown, "simulation", s.args.timeout, allowed_exits=self.finished)
        if clock.proc.returncode != 0:
            raise MissionFailed(f"sim_clock exited with {clock.proc.returncode}:\n{clock.log_text()[-4000:]}")
        self.stages["simulation_s"] = round(time.monotonic() - t_sim, 1)
        graph.spin_until(lambda: self.board.get(names.SIM_CLOCK, SIMULATION_ENDED) is not None,
                         "sim_clock (its run summary)", STATUS_WAIT_S, allowed_exits=self.finished, proc=clock)
        self.stages["clock"] = self.board.get(names.SIM_CLOCK, SIMULATION_ENDED)
        print(f"mission: simulation ended after {self.stages['simulation_s']} s", flush=True)

    def start_world(self, plan):
        """The world node (the world's truth in flight and the leads' consensus), once the
        plan is out: it judges the clock's checkpoints; the router may go from now on."""
        graph, args = self.graph, self.setup.args
        world = graph.start(names.ROUTER, names.WORLD, [
            "--ros-args", "-p", f"mission_file:={os.path.abspath(args.mission_file)}",
            "-p", f"formation_file:={self.formation_file}", "-p", f"planner_file:={os.path.abspath(args.planner_config)}",
            "-p", f"terrain_timeout:={TERRAIN_WAIT_S}"])
        graph.spin_until(lambda: self.board.get(names.WORLD, READY) is not None, "world (ready)", TERRAIN_WAIT_S,
                         proc=world)
        graph.expendable.add(next(p for p in graph.procs if p.name == names.ROUTER))
        self._waited("world_s", f"world node ready ({len(plan.routes)} sub-swarms decide by consensus)")

    def close_bag(self) -> str:
        """Wait for the recorder to close its bag; its path."""
        graph = self.graph
        graph.spin_until(lambda: not self.recorder.alive(), "recorder (closing the bag)", 120.0,
                         allowed_exits=self.finished)
        graph.spin_until(lambda: self.board.get(names.RECORDER, BAG_CLOSED) is not None,
                         "recorder (closing its bag)", STATUS_WAIT_S, allowed_exits=self.finished, proc=self.recorder)
        closed = self.board.get(names.RECORDER, BAG_CLOSED)
        # counted by the recorder: a state its first reader missed and no refetch found
        self.stages["states_never_recorded"] = closed["states_never_recorded"]
        # what each agent host said at its end (subscriptions made, anew after a stall, bogus states)
        self.stages["hosts"] = self.board.of_event(HOST_DONE)
        return closed["bag"]


def _tell_stopped_bag(bag_path):
    """After a mission stopped early: its bag made readable if its recorder could not close it
    (killed), and its result (INCOMPLETE, with the reason) printed."""
    if not bag_path or not os.path.isdir(bag_path):
        print("mission: no bag (the recorder had not started)", flush=True)
        return
    from rosbags.rosbag2 import ReaderError

    from .bag import BagError, needs_reindex, reindex
    from .report import read_result
    try:
        if needs_reindex(bag_path):
            counts = reindex(bag_path)
            print(f"mission: bag {bag_path}: its recorder did not close it; reindexed "
                  f"({sum(counts.values())} messages)", flush=True)
        result = read_result(bag_path)
    except (BagError, ReaderError, OSError, ValueError) as exc:     # what the bag readers raise on a broken file
        print(f"mission: bag {bag_path}: unreadable ({type(exc).__name__}: {exc})", flush=True)
        return
    print(f"mission: bag {bag_path}", flush=True)
    print("mission: result: " + (result_line(result) if result else "none recorded (no plan or no tick in the bag)"),
          flush=True)


def _chaos_while_planning(graph, chaos, terrain_args, announced):
    """The planning faults, each on progress: the planner once it announces enough solved
    jobs, then (or at once without a planner fault) the terrain server restarted."""
    if chaos.planner is not None and not chaos.done("planner"):
        planner = next(p for p in graph.procs if p.name == names.planner_name(chaos.planner))
        jobs = announced[planner.name].jobs_done if planner.name in announced else 0
        if jobs < chaos.planner_after_jobs:
            return
        graph.kill(planner, f"after {jobs} finished jobs, while the router plans")
        chaos.injected.append(dict(fault="planner", planner=planner.name, after_jobs=jobs))
    if chaos.restart_terrain and not chaos.done("terrain"):
        old = next(p for p in graph.procs if p.name == names.TERRAIN_SERVER)
        graph.kill(old, "while the router plans; starting it again")
        graph.start(names.TERRAIN_SERVER, names.TERRAIN_SERVER, terrain_args,
                    name=f"{names.TERRAIN_SERVER}_restarted", enclave=names.TERRAIN_SERVER)
        chaos.injected.append(dict(fault="terrain", restarted=True))


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def _on_middleware(args, argv):
    """--rmw and --secure: the keystore checked (made first, for this mission's graph, if it
    does not exist), then this launcher run again on the middleware, since its own node's rclpy
    loads the middleware at start (swarm_processes.run_again_on); returns only when done."""
    if args.secure:
        args.rmw = "cyclonedds"
    if args.rmw is None:
        args.rmw, why = default_middleware()
        if why and MIDDLEWARE_MARK not in os.environ:
            print(f"mission: {why}", flush=True)
    keystore = args.keystore if args.secure else None
    if runs_on(args.rmw, keystore):
        return
    if args.secure:
        from .keystore import KeystoreError, check_keystore, create_keystore, mission_shape
        from .security import graph_grants
        try:
            grants = graph_grants(mission_shape(args.mission_file, args.hosts, args.planners))
            if not os.path.exists(keystore):
                create_keystore(keystore, grants)
                print(f"mission: made keystore {keystore} for this mission's graph ({len(grants)} enclaves)", flush=True)
            check_keystore(keystore, grants)
        except KeystoreError as exc:
            raise MissionFailed(f"--secure: {exc}") from None
    print(f"mission: middleware {args.rmw}" + (f", DDS Security enforced (keystore {keystore})" if args.secure else ""),
          flush=True)
    try:
        run_again_on(args.rmw, [executable("swarm_bringup", "mission"), *argv], keystore)
    except MiddlewareError as exc:
        raise MissionFailed(f"--rmw {args.rmw}: {exc}") from None


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parse_args(argv)
    # SIGTERM (a supervisor, a test's timeout) stops the mission like Ctrl-C: every node stopped
    signal.signal(signal.SIGTERM, _interrupt)
    try:
        _on_middleware(args, argv)
        return run_mission(args)
    except MissionFailed as exc:
        print(f"mission: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("mission: interrupted; every process stopped", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
