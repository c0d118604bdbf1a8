"""Run the swarm through the ROS graph: the sim clock and agent hosts as separate processes,
plus an observer in this process that records every UAV state (raw CDR, decoded after the
run so that it does not compete with the agents) and watches the live graph for the number
of state subscriptions each agent holds. Used by the equivalence test and the scalability
benchmark."""
import os
import re
import time
from dataclasses import dataclass, field

import numpy as np

from swarm_processes import NodeProcess, in_ros_env, isolated_ros_env, release_domain

ROOT = os.environ.get("SWARM_ROOT", os.getcwd())
STATE_TOPIC = re.compile(r"^/swarm/uav_(\d+)/state$")


@dataclass
class GraphRun:
    wall_s: float                       # clock start to clock end (the clock's own figure)
    clock_summary: dict
    startup_s: float                    # first process started to the first tick (nodes, discovery, kernels)
    total_s: float                      # first process started to the last one stopped
    max_state_subscriptions: int        # most state subscriptions any agent held (graph API)
    positions: dict = field(default_factory=dict)   # (uav, tick) -> (x, y, z), latest epoch
    logs: dict = field(default_factory=dict)


def host_slices(num_uavs, hosts):
    """(first UAV, UAVs) of each agent host: the swarm split as evenly as it goes, in id order
    (the launcher's and this runner's one rule)."""
    per = -(-num_uavs // hosts)
    return [(first, min(per, num_uavs - first)) for first in range(0, num_uavs, per)]


RECORD_STEPS_MARGIN = 64    # history beyond one state per 0.1 s of the run (steps >= 0.1 s)
DRAIN_IDLE_S = 1.0          # after the run, the observer stops once this long passes with no state
DRAIN_MAX_S = 60.0          # and at most this long after the clock ended (hosts wait <= 10 s for acks)


def run_swarm_graph(num_uavs, duration_s, routes_file, log_dir, schedule="lockstep", hosts=2,
                    formation_file=None, overrides=(), terrain_params_file=None, record=True,
                    monitor=True, timeout_s=900.0, domain_id=None, place=None, attach=None):
    """Run one simulation; raise RuntimeError with the failing process's log on failure.
    place(label, env) -> (env, wrapper) puts each process on a host: "sim_clock",
    "agent_host_K", "terrain_server", and "observer" (this process's own node, whose
    wrapper is ignored): its environment and the command it runs under (for example
    `ip netns exec NAMESPACE` for a host on the far side of an emulated link). attach(node)
    is called with the observer's node before the clock starts, for a test's own entities
    (a fault injector following the agents' states); they are spun with the observer, and
    if it returns a callable, the clock starts only once that returns True."""
    import rclpy
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    launched = time.time()
    formation_file = formation_file or os.path.join(ROOT, "config", "formation.yaml")
    base_env = isolated_ros_env(domain_id)
    place = place or (lambda label, env: (env, ()))
    env = place("observer", base_env)[0]
    os.makedirs(log_dir, exist_ok=True)
    common = ["--ros-args", "--params-file", formation_file]
    for key, value in overrides:
        common += ["-p", f"{key}:={value}"]
    procs = []
    if terrain_params_file:
        terrain_env, wrapper = place("terrain_server", base_env)
        procs.append(NodeProcess("terrain_server", "terrain_server",
                                 ["--ros-args", "--params-file", terrain_params_file], env=terrain_env,
                                 log_path=os.path.join(log_dir, "terrain_server.log"), cwd=ROOT,
                                 wrapper=wrapper))
    terrain_arg = "terrain_service:=/terrain_server/get_terrain" if terrain_params_file else "terrain_service:=''"
    clock_args = common + ["-p", f"num_uavs:={num_uavs}", "-p", f"duration_s:={float(duration_s)}",
                           "-p", f"schedule:={schedule}"]
    # A recorded run keeps every state of the run in each writer's history: a reliable
    # KEEP_LAST writer overwrites what a lagging reader (this observer) has not taken yet.
    depth = ["-p", f"history_depth:={RECORD_STEPS_MARGIN + int(duration_s / 0.1)}"] if record else []
    agent_hosts = []
    for k, (first, count) in enumerate(host_slices(num_uavs, hosts)):
        host_env, wrapper = place(f"agent_host_{k}", base_env)
        agent_hosts.append(NodeProcess("uav_agent", "agent_host", common + depth + [
            "-r", f"__node:=agent_host_{k}", "-p", f"routes_file:={routes_file}", "-p", terrain_arg,
            "-p", f"first_uav:={first}", "-p", f"num_agents:={count}"], env=host_env,
            log_path=os.path.join(log_dir, f"agent_host_{k}.log"), wrapper=wrapper))
    procs += agent_hosts
    raw = {}
    last_taken = [time.monotonic()]         # when the observer last took a state
    max_subs = 0

    def take(data, uav):
        raw.setdefault(uav, []).append(data)
        last_taken[0] = time.monotonic()

    try:
        with in_ros_env(env):
            rclpy.init()
            try:
                from rclpy.experimental import EventsExecutor
                node = Node("swarm_observer")
                # the observer takes every state of the swarm (tens of thousands in a warp
                # window's burst): spin_once's per-call wait set would fall seconds behind
                executor = EventsExecutor()
                executor.add_node(node)
                from sim_clock.status import StatusBoard
                board = StatusBoard(node)     # the clock's summary, the hosts' subscription counts
                qos = QoSProfile(depth=max(4096, RECORD_STEPS_MARGIN + int(duration_s / 0.1)),
                                 reliability=ReliabilityPolicy.RELIABLE,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
                from swarm_msgs.msg import ProcessStatus, UavState
                subs = []
                if record:
                    for uav in range(num_uavs):
                        subs.append(node.create_subscription(
                            UavState, f"/swarm/uav_{uav}/state",
                            lambda data, u=uav: take(data, u), qos, raw=True))
                attached_ready = (attach(node) if attach else None) or (lambda: True)
                deadline = time.monotonic() + timeout_s
                # the clock starts only once the observer hears every agent: a state published
                # before its reader matched could be overwritten in the writer's history
                while not (all(s.get_publisher_count() > 0 for s in subs) and attached_ready()):
                    executor.spin_once(timeout_sec=0.05)
                    dead = [p for p in procs if not p.alive()]
                    if dead or time.monotonic() > deadline:
                        what = f"{dead[0].label} exited:\n{dead[0].log_text()[-3000:]}" if dead else "timeout"
                        raise RuntimeError(f"agents never appeared on their state topics ({what})")
                clock_env, wrapper = place("sim_clock", base_env)
                clock = NodeProcess("sim_clock", "sim_clock", clock_args, env=clock_env,
                                    log_path=os.path.join(log_dir, "sim_clock.log"), wrapper=wrapper)
                procs.append(clock)
                last_poll = 0.0
                while clock.alive():
                    executor.spin_once(timeout_sec=0.05)
                    now = time.monotonic()
                    if monitor and now - last_poll > 0.5:
                        last_poll = now
                        max_subs = max(max_subs, _most_state_subscriptions(node))
                    if now > deadline:
                        raise RuntimeError(f"swarm run exceeded {timeout_s:.0f} s")
                    dead = [p for p in procs if p is not clock and not p.alive() and p.proc.returncode]
                    if dead:
                        raise RuntimeError(f"{dead[0].label} exited with {dead[0].proc.returncode}:\n"
                                           + dead[0].log_text()[-3000:])
                # drain: the hosts leave once this reader has acknowledged all their states,
                # then what is still queued is taken until a second passes with nothing new
                drain_end = min(deadline, time.monotonic() + DRAIN_MAX_S)
                while time.monotonic() < drain_end and (
                        any(p.alive() for p in agent_hosts) or time.monotonic() - last_taken[0] < DRAIN_IDLE_S):
                    executor.spin_once(timeout_sec=0.05)
                executor.remove_node(node)
                node.destroy_node()
            finally:
                rclpy.try_shutdown()
        for p in agent_hosts:
            p.proc.wait(timeout=120)
    finally:
        for p in procs:
            p.stop()
        if domain_id is None:           # leased here; a given domain is its caller's to keep
            release_domain(base_env)
    logs = {p.label + str(i): p.log_text() for i, p in enumerate(procs)}
    if clock.proc.returncode != 0:
        raise RuntimeError(f"sim_clock exited with {clock.proc.returncode}:\n{clock.log_text()[-3000:]}")
    summary = board.get("sim_clock", ProcessStatus.EVENT_SIMULATION_ENDED)
    if summary is None:
        raise RuntimeError("sim_clock did not report the end of the simulation:\n" + clock.log_text()[-3000:])
    for done in board.of_event(ProcessStatus.EVENT_HOST_DONE).values():
        max_subs = max(max_subs, int(done["most_state_subscriptions"]))
    started = summary.get("started_unix")
    run = GraphRun(summary["wall_s"], summary, started - launched if started else float("nan"),
                   time.time() - launched, max_subs, logs=logs)
    if record:
        run.positions = _decode(raw, num_uavs, summary["sim_time_s"] / summary["step_s"], summary["epoch"])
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
        if namespace != "/swarm" or not name.startswith("uav_"):
            continue
        try:
            topics = node.get_subscriber_names_and_types_by_node(name, namespace)
        except Exception:          # the node left the graph between the two calls
            continue
        most = max(most, sum(1 for topic, _ in topics if STATE_TOPIC.match(topic)))
    return most


def _decode(raw, num_uavs, end_tick, last_epoch):
    """(uav, tick) -> position of the latest epoch, from the agents' states alone: a state
    that is not one of theirs (another UAV's id, not finite, past the end or of an epoch the
    clock never granted, as a rogue publisher sends) is left out, and of two states of one
    epoch the first stays (a replayed or forged copy comes later)."""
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
            key = (uav, tick)
            if key not in best or epoch > best[key][0]:
                best[key] = (epoch, (x, y, z))
    return {key: np.array(value[1]) for key, value in best.items()}
