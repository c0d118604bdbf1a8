"""Run the swarm through the ROS graph: the sim clock and agent hosts as separate processes,
plus an observer in this process that records every UAV state (raw CDR, decoded after the
run so that it does not compete with the agents) and watches the live graph for the number
of state subscriptions each agent holds. Used by the equivalence test and the scalability
benchmark."""
import os
import time
from dataclasses import dataclass, field

import numpy as np

from sim_clock.protocol import voided_after
from swarm_contracts import names
from swarm_contracts.status import HOST_DONE, SIMULATION_ENDED
from swarm_processes import enclave_args, in_ros_env, isolated_ros_env, release_domain

from .graph import Graph, agent_host_args, clock_args, host_slices, record_history_depth

ROOT = os.environ.get("SWARM_ROOT", os.getcwd())
OBSERVER = "swarm_observer"     # the harness's own node (and its enclave: security.harness_grants)


@dataclass
class GraphRun:
    wall_s: float                       # clock start to clock end (the clock's own figure)
    clock_summary: dict
    startup_s: float                    # first process started to the first tick (nodes, discovery, kernels)
    total_s: float                      # first process started to the last one stopped
    max_state_subscriptions: int        # most state subscriptions any agent held (graph API)
    positions: dict = field(default_factory=dict)   # (uav, tick) -> (x, y, z), latest epoch
    logs: dict = field(default_factory=dict)
    host_done: dict = field(default_factory=dict)   # agent host -> what it said at its end (HOST_DONE)


DRAIN_IDLE_S = 1.0          # after the run, the observer stops once this long passes with no state
DRAIN_MAX_S = 60.0          # and at most this long after the clock ended (hosts wait <= 10 s for acks)


@dataclass
class GraphSpec:
    """One harness run: the swarm, its routes and timing, where it runs and what is watched.
    place(label, env) -> (env, wrapper) puts each process on a host: "sim_clock",
    "agent_host_K", "terrain_server", and "observer" (this process's own node, whose wrapper
    is ignored): its environment and the command it runs under (for example `ip netns exec
    NAMESPACE` for a host on the far side of an emulated link). attach(node) is called with
    the observer's node before the clock starts, for a test's own entities (a fault injector
    following the agents' states); they are spun with the observer, and if it returns a
    callable, the clock starts only once that returns True."""
    num_uavs: int
    duration_s: float
    routes_file: str
    log_dir: str
    schedule: str = "lockstep"
    hosts: int = 2
    formation_file: str = None
    overrides: tuple = ()
    terrain_params_file: str = None
    record: bool = True
    monitor: bool = True
    timeout_s: float = 900.0
    domain_id: int = None
    place: object = None
    attach: object = None


def run_swarm_graph(num_uavs, duration_s, routes_file, log_dir, **options) -> GraphRun:
    """Run one simulation (GraphSpec's fields as keywords); raise RuntimeError with the
    failing process's log on failure."""
    return HarnessRun(GraphSpec(num_uavs, duration_s, routes_file, log_dir, **options)).run()


class HarnessRun:
    """The harness's run in its parts: the hosts started, the observer taking every state
    while the clock runs, the states drained, and the run's figures."""

    def __init__(self, spec: GraphSpec):
        self.spec = spec
        self.launched = time.time()
        self.base_env = isolated_ros_env(spec.domain_id)
        self.place = spec.place or (lambda label, env: (env, ()))
        os.makedirs(spec.log_dir, exist_ok=True)
        self.graph = Graph(self.place("observer", self.base_env)[0], spec.log_dir, spec.timeout_s,
                           what="the swarm run")
        self.graph.spin_s = 0.05
        formation_file = spec.formation_file or os.path.join(ROOT, "config", "formation.yaml")
        self.common = ["--ros-args", "--params-file", formation_file]
        for key, value in spec.overrides:
            self.common += ["-p", f"{key}:={value}"]
        self.raw = {}                       # uav -> raw CDR states, decoded after the run
        self.rollbacks = []                 # (to_tick, new epoch) of every /swarm/rollback
        self.last_taken = time.monotonic()  # when the observer last took a state
        self.max_subs = 0
        self.hosts, self.clock, self.board = [], None, None

    def run(self) -> GraphRun:
        import rclpy
        try:
            self.start_hosts()
            with in_ros_env(self.graph.env):
                rclpy.init(args=["--ros-args", *enclave_args(self.graph.env, OBSERVER)])
                try:
                    self.observe()
                finally:
                    rclpy.try_shutdown()
            for p in self.hosts:
                p.proc.wait(timeout=120)
        finally:
            self.graph.stop_all()
            if self.spec.domain_id is None:     # leased here; a given domain is its caller's to keep
                release_domain(self.base_env)
        return self.figures()

    def _start(self, label, package, executable, args, cwd=None):
        env, wrapper = self.place(label, self.base_env)
        return self.graph.start(package, executable, args, name=label, env=env, wrapper=wrapper, cwd=cwd)

    def start_hosts(self):
        """The terrain server (when the run has one) and the agent hosts."""
        s = self.spec
        if s.terrain_params_file:
            self._start(names.TERRAIN_SERVER, names.TERRAIN_SERVER, names.TERRAIN_SERVER,
                        ["--ros-args", "--params-file", s.terrain_params_file], cwd=ROOT)
        service = names.GET_TERRAIN if s.terrain_params_file else "''"      # empty: flat ground
        terrain_arg = f"terrain_service:={service}"
        # A recorded run keeps every state of the run in each writer's history: a reliable
        # KEEP_LAST writer overwrites what a lagging reader (this observer) has not taken yet.
        depth = ["-p", f"history_depth:={self._history()}"] if s.record else []
        for k, (first, count) in enumerate(host_slices(s.num_uavs, s.hosts)):
            self.hosts.append(self._start(names.agent_host_name(k), "uav_agent", names.AGENT_HOST, agent_host_args(
                self.common + depth, k, first, count, ["-p", f"routes_file:={s.routes_file}", "-p", terrain_arg])))

    def _history(self):
        return record_history_depth(self.spec.duration_s)     # steps of at least 0.1 s

    def _take(self, data, uav):
        self.raw.setdefault(uav, []).append(data)
        self.last_taken = time.monotonic()

    def observe(self):
        """The observer: every state taken (raw), the clock started once every agent is heard,
        the run watched until the clock ends, then what is still queued drained."""
        from rclpy.experimental import EventsExecutor
        from rclpy.node import Node
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

        from swarm_contracts.qos import EVENT_QOS
        from swarm_contracts.status import StatusBoard
        from swarm_msgs.msg import Rollback, UavState
        s, graph = self.spec, self.graph
        node = graph.node = Node(OBSERVER)
        # the observer takes every state of the swarm (tens of thousands in a warp window's
        # burst): spin_once's per-call wait set would fall seconds behind
        executor = EventsExecutor()
        executor.add_node(node)
        graph.spin = executor.spin_once
        self.board = StatusBoard(node)     # the clock's summary, the hosts' subscription counts
        qos = QoSProfile(depth=max(4096, self._history()), reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
        subs = [node.create_subscription(UavState, names.state_topic(uav), lambda data, u=uav: self._take(data, u),
                                         qos, raw=True) for uav in range(s.num_uavs)] if s.record else []
        node.create_subscription(Rollback, names.ROLLBACK,
                                 lambda r: self.rollbacks.append((int(r.to_tick), int(r.epoch))), EVENT_QOS)
        attached_ready = (s.attach(node) if s.attach else None) or (lambda: True)
        # the clock starts only once the observer hears every agent: a state published
        # before its reader matched could be overwritten in the writer's history
        graph.spin_until(lambda: all(sub.get_publisher_count() > 0 for sub in subs) and attached_ready(),
                         "the agents on their state topics", s.timeout_s)
        self.clock = self._start(names.SIM_CLOCK, names.SIM_CLOCK, names.SIM_CLOCK,
                                 clock_args(self.common, s.num_uavs, s.duration_s, s.schedule))
        last_poll = [0.0]

        def clock_ended():
            now = time.monotonic()
            if s.monitor and now - last_poll[0] > 0.5:
                last_poll[0] = now
                self.max_subs = max(self.max_subs, _most_state_subscriptions(node))
            return not self.clock.alive()
        graph.spin_until(clock_ended, "the simulation", s.timeout_s, allowed_exits=graph.procs)
        # drain: the hosts leave once this reader has acknowledged all their states, then
        # what is still queued is taken until a second passes with nothing new
        drain_end = min(graph.deadline, time.monotonic() + DRAIN_MAX_S)
        while time.monotonic() < drain_end and (
                any(p.alive() for p in self.hosts) or time.monotonic() - self.last_taken < DRAIN_IDLE_S):
            executor.spin_once(timeout_sec=0.05)
        executor.remove_node(node)
        node.destroy_node()

    def figures(self) -> GraphRun:
        """The run's figures from the clock's and the hosts' status messages, and the states."""
        s, clock = self.spec, self.clock
        logs = {p.name + str(i): p.log_text() for i, p in enumerate(self.graph.procs)}
        if clock.proc.returncode != 0:
            raise RuntimeError(f"sim_clock exited with {clock.proc.returncode}:\n{clock.log_text()[-3000:]}")
        summary = self.board.get(names.SIM_CLOCK, SIMULATION_ENDED)
        if summary is None:
            raise RuntimeError("sim_clock did not report the end of the simulation:\n" + clock.log_text()[-3000:])
        max_subs = self.max_subs
        done = self.board.of_event(HOST_DONE)
        for said in done.values():
            max_subs = max(max_subs, int(said["most_state_subscriptions"]))
        started = summary.get("started_unix")
        run = GraphRun(summary["wall_s"], summary, started - self.launched if started else float("nan"),
                       time.time() - self.launched, max_subs, logs=logs, host_done=done)
        if s.record:
            run.positions = _decode(self.raw, s.num_uavs, summary["sim_time_s"] / summary["step_s"], summary["epoch"],
                                    voided_after(self.rollbacks))
        return run


def deviation_from_batch(positions, track, num_uavs):
    """(largest deviation in metres, [(uav, tick) never seen]) of a graph run's positions
    from a batch run's Track: every UAV at every tick the batch engine recorded."""
    worst, missing = 0.0, []
    for tick, position in zip(track.ticks, track.position):
        for uav in range(num_uavs):
            got = positions.get((uav, tick))
            if got is None:
                missing.append((uav, tick))
            else:
                worst = max(worst, float(np.abs(got - position[uav]).max()))
    return worst, missing


def _most_state_subscriptions(node) -> int:
    most = 0
    for name, namespace in node.get_node_names_and_namespaces():
        if namespace != names.SWARM_NAMESPACE or not name.startswith(names.uav_node_name("")):
            continue
        try:
            subscribed = node.get_subscriber_names_and_types_by_node(name, namespace)
        except Exception:          # the node left the graph between the two calls
            continue
        most = max(most, sum(1 for topic, _ in subscribed if names.is_state_topic(topic)))
    return most


def _decode(raw, num_uavs, end_tick, last_epoch, voided=None):
    """(uav, tick) -> position of the latest epoch, from the agents' states alone: a state
    that is not one of theirs (another UAV's id, not finite, past the end or of an epoch the
    clock never granted, as a rogue publisher sends) is left out, so is a state a rollback
    voided (voided: protocol.voided_after of the run's rollbacks), and of two states of one
    epoch the first stays (a replayed or forged copy comes later)."""
    voided = voided or {}
    from uav_agent.ros_io import state_record
    from uav_agent.state_codec import defect, read_tick
    best = {}
    for uav, items in raw.items():
        for data in items:
            if read_tick(data) is not None and defect(data, uav, num_uavs):
                continue
            uav_id, tick, epoch, x, y, z = state_record(data)[:6]
            if uav_id != uav or tick > end_tick or epoch > last_epoch or not np.isfinite((x, y, z)).all():
                continue
            if tick > voided.get(epoch, tick):
                continue
            key = (uav, tick)
            if key not in best or epoch > best[key][0]:
                best[key] = (epoch, (x, y, z))
    return {key: np.array(value[1]) for key, value in best.items()}
