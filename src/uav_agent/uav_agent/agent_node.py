"""UAV agent nodes and the agent host.

Each agent is one node, /swarm/uav_<id>, holding one UAV: it is stepped by /swarm/tick (the
process's host node takes each tick once and hands it to its agents), publishes
/swarm/uav_<id>/state and /swarm/ack, and subscribes ONLY to the state topics of its
neighbours (at most 13; a neighbour it dropped keeps its subscription while there is room).

`agent_host` runs K agent nodes in one process (like a component container): the host node
(`agent_host`, parameters from config/formation.yaml) loads the routes (a file, or the
router's latched MissionPlan), fetches the terrain from the terrain server, and creates lean
agent nodes (no parameter services, no rosout) on rclpy's EventsExecutor. `uav_agent` is
the same with one agent, chosen by the `uav_id` parameter:
  agent_host --ros-args --params-file config/formation.yaml -p first_uav:=0 -p num_agents:=50
  uav_agent --ros-args --params-file config/formation.yaml -p uav_id:=7
"""
import json
import sys
import time
from dataclasses import asdict, dataclass

import rclpy
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message

from sim_clock.protocol import DEFAULT_MAX_WINDOW, FLAG_WAITING, MAX_WINDOW_STEPS, neighbour_depth
from sim_clock.schedule import Grant
from swarm_contracts import names, timeouts
from swarm_contracts.parameters import declare, setting, table
from swarm_contracts.qos import EVENT_QOS, LATCHED_QOS, TICK_QOS, ack_qos, state_qos
from swarm_contracts.status import HOST_DONE, READY, StatusWriter, node_or_exit
from swarm_msgs.msg import MissionPlan, Tick, TickAck, UavState
from terrain_server.client import fetch_terrain
from terrain_server.errors import TerrainInputError

from . import model as m
from . import state_codec
from .agent import AgentCore, warm_up
from .formation import FORMATION_FIELDS, SwarmInputError, formation_from_dict
from .revision import revise
from .ros_io import (
    elevation_from_response,
    message_defect,
    message_view,
    neighbour_state,
    revision_from_plan,
    routes_from_plan,
    state_bytes,
    state_topic,
)
from .scenarios import load_routes
from .swarm import build_swarm


@dataclass(frozen=True)
class HostSettings:
    """An agent host's own parameters (its formation's are Formation's)."""
    routes_file: str = setting("", "YAML file with the sub-swarm routes; empty: take the MissionPlan")
    plan_topic: str = setting(names.PLAN, "latched MissionPlan to take the routes from")
    plan_timeout: float = setting(600.0, "seconds to wait for the MissionPlan")
    terrain_service: str = setting(names.GET_TERRAIN, "GetTerrain service for terrain following; empty: flat ground")
    terrain_timeout: float = setting(timeouts.TERRAIN_S, "seconds to wait for the terrain server")
    first_uav: int = setting(0, "id of the first UAV this host flies")
    num_agents: int = setting(0, "UAVs this host flies (0: all from first_uav on)")
    uav_id: int = setting(-1, "uav_agent only: the one UAV this process flies (its formation slot is its id)")
    revisions_topic: str = setting(names.REVISIONS, "plan revisions in flight (every revision kept)")
    history_depth: int = setting(128, "states each agent's writer keeps (the recorder fetches a missed one from "
                                      "there): at least two windows")
    max_window: int = setting(DEFAULT_MAX_WINDOW, "the sim clock's max_window: a neighbour's state reader keeps "
                                                  "the states of two windows")
    exit_at_end: bool = setting(True, "exit when the clock ends the simulation")


HOST_PARAMETERS = table(HostSettings)


DELIVERY_WAIT_S = 10.0   # at the end, at most this long for readers to acknowledge every state
RESUBSCRIBE_AFTER_S = 2.0  # a step waiting this long for a neighbour's state subscribes to it anew
WAITING_REPORT_S = 0.5     # a step waiting this long says so to the clock (about once a second)


class AgentNode(Node):
    """One UAV: moves messages between the ROS graph and its AgentCore."""

    def __init__(self, core: AgentCore, depth: int, num_uavs: int, context=None, max_window=DEFAULT_MAX_WINDOW):
        """depth: the states this agent's writer keeps; max_window: the clock's longest window,
        which bounds what its neighbour readers keep (protocol.neighbour_depth)."""
        # no parameter, type description or log endpoints: 160 agents' would crowd discovery
        super().__init__(names.uav_node_name(core.uav), namespace=names.SWARM_NAMESPACE, start_parameter_services=False,
                         enable_rosout=False, context=context,
                         parameter_overrides=[Parameter("start_type_description_service", value=False)])
        self.core = core
        self.neighbour_depth = neighbour_depth(max_window)
        self.step_s = core.setup.formation.simTimeInterval
        self.state_pub = self.create_publisher(UavState, state_topic(core.uav), state_qos(depth))
        self.ack_pub = self.create_publisher(TickAck, names.ACK, ack_qos(num_uavs))
        self.neighbour_subs = {}             # uav -> subscription, oldest first
        self.max_subscriptions = 0
        self.subscriptions_made = 0
        self.resubscriptions = 0
        self.waiting_since = None            # when the pending step started waiting for states
        self.offences = set()                # (uav, reason) of the bogus states logged
        self.ended = False
        self.mode = Tick.MODE_SYNC
        self._reconcile()
        self._publish(core.current())
        self._ack(0, 0)                             # ready

    def _publish(self, published):
        c = self.core
        self.state_pub.publish(state_bytes(c.uav, c.subswarm, self.step_s, published.tick, c.epoch,
                                           published.state, published.nb_ids,
                                           published.carried_pos, self.mode))

    def _ack(self, tick, flags):
        self.ack_pub.publish(TickAck(uav_id=self.core.uav, tick=tick, epoch=self.core.epoch,
                                     flags=flags, sync_tick=tick, subswarm_id=self.core.subswarm,
                                     turns_passed=int(self.core.state[m.TURNS])))

    def on_tick(self, msg: Tick, switch=None):
        """switch: (set-up, revision) when a plan revision is in force from this tick."""
        if msg.window == 0:
            self.ended = True
            return
        if self.core.done:
            return
        self.mode = msg.mode
        self.core.start(Grant(msg.tick, msg.mode, msg.window, msg.epoch, list(msg.removed)))
        if switch is not None and not self.core.done:
            self.core.switch(*switch)
        if self.core.done:
            self.ended = True
            self._reconcile()
            return
        self._serve()

    def on_state(self, uav: int, data: bytes):
        """A neighbour's state, taken raw: its tick and epoch, and what the model reads of it
        checked (state_codec.defect); a bogus state is dropped and counted, and the first of
        each kind on a topic is logged."""
        n = self.core.setup.num_uavs
        head = state_codec.read_tick(data)
        if head is not None:
            why = state_codec.defect(data, uav, n)
        else:                                 # not our wire layout: let rclpy decode it
            try:
                msg = deserialize_message(data, UavState)
            except Exception as exc:          # noqa: BLE001 (rclpy raises its own types)
                msg, why = None, f"not a UavState ({type(exc).__name__})"
            if msg is not None:
                why = message_defect(msg, uav, n)
                head, data = (msg.tick, msg.epoch), message_view(msg)
        if why:
            self.core.reject(why)
        else:
            why = self.core.receive(uav, head[0], head[1], data)
        if why:
            if (uav, why) not in self.offences:
                self.offences.add((uav, why))
                self.get_logger().warn(f"dropping bogus states on {state_topic(uav)}: {why} "
                                       f"(first at tick {self.core.tick}; every one is counted)")
            return
        if self.core.grant is not None:
            self._serve()

    def _serve(self):
        result = self.core.advance()
        self._reconcile()
        if result is None:
            if self.waiting_since is None:
                self.waiting_since = time.monotonic()
            return
        self.waiting_since = None
        published, ack = result
        for p in published:
            self._publish(p)
        self._ack(ack.reached, ack.flags)

    def _reconcile(self):
        """Subscribe to every neighbour the core wants, never to more than 13 UAVs: a
        neighbour no longer wanted keeps its subscription while there is room (the oldest
        goes first), since a neighbourhood often flips back and forth between steps and
        destroying and re-creating a subscription each time loses deliveries (ros2/rclpy#1147)."""
        wanted = set() if self.core.done else set(self.core.wanted())
        spare = [u for u in self.neighbour_subs if u not in wanted]
        room = 0 if self.core.done else m.MAX_NEIGHBOURS - len(wanted)
        for uav in spare[: max(0, len(spare) - room)]:
            self.destroy_subscription(self.neighbour_subs.pop(uav))
        for uav in sorted(wanted - set(self.neighbour_subs)):
            self._subscribe(uav)
        self.max_subscriptions = max(self.max_subscriptions, len(self.neighbour_subs))

    def _subscribe(self, uav):
        self.neighbour_subs[uav] = self.create_subscription(
            UavState, state_topic(uav), lambda data, u=uav: self.on_state(u, data),
            state_qos(self.neighbour_depth), raw=True)
        self.subscriptions_made += 1

    def report_waiting(self, now):
        """A step that has waited WAITING_REPORT_S for neighbours' states says so on
        /swarm/ack (FLAG_WAITING), so that the clock does not declare this live agent lost
        with the dead neighbour it waits for."""
        if self.waiting_since is not None and now - self.waiting_since >= WAITING_REPORT_S:
            self._ack(self.core.tick, FLAG_WAITING)

    def resubscribe_stalled(self, now):
        """Safety net: a step that has waited RESUBSCRIBE_AFTER_S for some neighbours' states
        subscribes to them anew (the new reader gets their latched history)."""
        if self.waiting_since is None or now - self.waiting_since < RESUBSCRIBE_AFTER_S:
            return
        missing = self.core.missing()
        for uav in missing:
            if uav in self.neighbour_subs:
                self.destroy_subscription(self.neighbour_subs.pop(uav))
            self._subscribe(uav)
        if missing:
            self.resubscriptions += len(missing)
            self.get_logger().warn(f"tick {self.core.tick}: no state of {missing} after "
                                   f"{now - self.waiting_since:.1f} s; subscribed anew")
        self.waiting_since = now


class AgentHost(Node):
    """Loads the swarm set-up once and creates the agent nodes of this process."""

    def __init__(self, single=False):
        super().__init__(names.UAV_AGENT if single else names.AGENT_HOST)
        for name, f in FORMATION_FIELDS.items():
            default = list(f.default) if isinstance(f.default, tuple) else f.default
            self.declare_parameter(name, default, ParameterDescriptor(
                description=f"formation parameter {name} (config/formation.yaml)"))
        p = asdict(declare(self, HostSettings))
        if not 1 <= p["max_window"] <= MAX_WINDOW_STEPS:
            raise SwarmInputError(f"max_window={p['max_window']}: must be 1 to {MAX_WINDOW_STEPS} steps")
        formation = formation_from_dict(
            {name: self.get_parameter(name).value for name in FORMATION_FIELDS},
            where=f"{self.get_name()} parameters")
        routes, sizes, fly_over, timing = self._routes(p)
        terrain = self._terrain(p["terrain_service"], p["terrain_timeout"])
        t0 = time.perf_counter()
        self.setup = build_swarm(formation, routes, terrain, sizes, fly_over, timing)
        warm_up(self.setup)
        n = self.setup.num_uavs
        if single:
            if not 0 <= p["uav_id"] < n:
                raise SwarmInputError(f"uav_id={p['uav_id']}: the swarm has UAVs 0..{n - 1}")
            self.uavs = [p["uav_id"]]
        else:
            first = p["first_uav"]
            count = p["num_agents"] or n - first
            if not (0 <= first < n and 1 <= count and first + count <= n):
                raise SwarmInputError(f"first_uav={first}, num_agents={p['num_agents']}: the swarm "
                                      f"has UAVs 0..{n - 1}")
            self.uavs = list(range(first, first + count))
        self.agents = [AgentNode(AgentCore(u, self.setup, neighbour_state), p["history_depth"], n,
                                 context=self.context, max_window=p["max_window"]) for u in self.uavs]
        self.exit_at_end = p["exit_at_end"]
        # one /swarm/tick subscription per process, handed to each of its agents: 160 agents
        # each taking every tick from DDS cost 160 deliveries per step
        self.create_subscription(Tick, names.TICK, self._on_tick, TICK_QOS)
        # plan revisions: each taken at its own tick; a tick whose revision has not come yet waits
        self.revisions = {}                  # number -> MissionPlan
        self.applied = 0                     # latest revision in the set-up
        self.held = None                     # a tick waiting for its revision
        self.create_subscription(MissionPlan, p["revisions_topic"], self._on_revision, EVENT_QOS)
        self.create_timer(1.0, self._check_stalls)
        t = self.setup.timing
        if t is not None and t.planned_s:
            self.get_logger().info(
                f"time on target at {t.goal_s:.1f} s: cruise " + ", ".join(
                    f"sub-swarm {s} {t.cruise[s]:.1f} m/s" + (f" + stretch {t.stretch_m[s]:.0f} m" if s in t.stretch_m
                                                              else "") for s in sorted(t.planned_s)))
        self.get_logger().info(
            f"flying UAVs {self.uavs[0]}..{self.uavs[-1]} of {n} in {len(self.setup.route_len)} "
            f"sub-swarms ({'terrain following' if terrain is not None else 'flat ground'}); "
            f"set-up and kernels {time.perf_counter() - t0:.1f} s; ready")

    def _routes(self, p):
        if p["routes_file"]:
            return load_routes(p["routes_file"]) + (None, None)
        plans = []
        sub = self.create_subscription(MissionPlan, p["plan_topic"], plans.append, LATCHED_QOS)
        self.get_logger().info(f"waiting for the mission plan on {p['plan_topic']}")
        deadline = time.monotonic() + p["plan_timeout"]
        while not plans and time.monotonic() < deadline:
            rclpy.spin_once(self, timeout_sec=0.5)
        self.destroy_subscription(sub)
        if not plans:
            raise SwarmInputError(f"plan_topic: no MissionPlan on {p['plan_topic']} within "
                                  f"{p['plan_timeout']:.0f} s")
        return routes_from_plan(plans[-1])

    def _terrain(self, service, timeout):
        if not service:
            return None
        try:
            return elevation_from_response(fetch_terrain(self, service, timeout))
        except TerrainInputError as exc:
            raise SwarmInputError(str(exc)) from None

    def _on_revision(self, msg):
        self.revisions[int(msg.revision)] = msg
        if self.held is not None:
            held, self.held = self.held, None
            self._on_tick(held)

    def _on_tick(self, msg):
        switch = None
        if msg.window and msg.plan_revision > self.applied:
            if any(r not in self.revisions for r in range(self.applied + 1, msg.plan_revision + 1)):
                self.held = msg
                self.get_logger().info(f"tick {msg.tick}: waiting for plan revision {msg.plan_revision}")
                return
            for number in range(self.applied + 1, msg.plan_revision + 1):
                revision = revision_from_plan(self.revisions[number])
                self.setup = revise(self.setup, revision)
                self.applied = number
                if revision.tick == msg.tick:
                    switch = (self.setup, revision)
            self.get_logger().info(f"tick {msg.tick}: plan revision {self.applied} in force "
                                   f"({self.revisions[self.applied].cause})")
        for agent in self.agents:
            agent.on_tick(msg, switch)

    def _check_stalls(self):
        now = time.monotonic()
        for agent in self.agents:
            agent.report_waiting(now)
            agent.resubscribe_stalled(now)

    @property
    def finished(self) -> bool:
        return self.exit_at_end and all(a.ended for a in self.agents)


def run(single: bool, args=None):
    name = names.UAV_AGENT if single else names.AGENT_HOST
    host = node_or_exit(name, lambda: AgentHost(single), (SwarmInputError,), args)
    status = StatusWriter(host)         # matched with the launcher's reader long before the end
    status.send(READY, first_uav=host.uavs[0], uavs=len(host.uavs), num_uavs=host.setup.num_uavs)
    executor = EventsExecutor()
    executor.add_node(host)
    for agent in host.agents:
        executor.add_node(agent)
    try:
        while rclpy.ok() and not host.finished:
            executor.spin_once(timeout_sec=0.5)
        # Deliver before leaving: a reader that lags (the recorder, an observer) would lose
        # the last states still unacknowledged when this process's writers go away.
        deadline = time.monotonic() + DELIVERY_WAIT_S
        for agent in host.agents:
            left = max(0.0, deadline - time.monotonic())
            agent.state_pub.wait_for_all_acked(Duration(seconds=left))
        most = max(a.max_subscriptions for a in host.agents)
        made = sum(a.subscriptions_made for a in host.agents)
        again = sum(a.resubscriptions for a in host.agents)
        rejected = {}
        for agent in host.agents:
            for why, count in agent.core.rejected.items():
                rejected[why] = rejected.get(why, 0) + count
        host.get_logger().info(f"simulation ended; most state subscriptions of one agent: {most}; "
                               f"{made} neighbour subscriptions made ({again} anew after a stall); "
                               f"bogus neighbour states dropped: {json.dumps(rejected, sort_keys=True)}")
        status.send_last(HOST_DONE, most_state_subscriptions=most, subscriptions_made=made, resubscriptions=again,
                         rejected=rejected)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        # Shutting the context down removes every agent's entities at once; destroying K
        # nodes one by one took over 30 s for 160 agents (each removal is announced to the
        # whole graph).
        t0 = time.monotonic()
        executor.shutdown()
        rclpy.try_shutdown()
        print(f"{name}: shut down in {time.monotonic() - t0:.1f} s", file=sys.stderr, flush=True)


def host_main(args=None):
    run(single=False, args=args)


def agent_main(args=None):
    run(single=True, args=args)
