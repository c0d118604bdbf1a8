"""recorder node: writes every mission topic to a rosbag2 bag with MCAP storage (rosbags).

Subscribes raw (the bytes go to the bag untouched) to each topic of the mission as it appears
in the graph, with the QoS its publishers offer; embeds every message definition so that
Foxglove and rosbags decode swarm_msgs. Log times are sim time, as `ros2 bag record
--use-sim-time` records them: a state at its tick's time, a tick, ack or /clock at its own,
anything else at the latest tick's (0 before the mission starts), so the bag plays at the
mission's own pace. Adds 3-D markers for the planned routes (/mission/markers) and for the
UAVs (/swarm/markers, every marker_period_s of sim time, from the states of that tick), and
on a georeferenced terrain each sub-swarm's position as sensor_msgs/NavSatFix
(/swarm/subswarm_<k>/fix, same ticks) and the routes, targets and threat rings as
foxglove_msgs/GeoJSON (/mission/geojson) for Foxglove's Map panel, beside the terrain
server's terrain and threat markers and /tf_static. Closes a chunk every flush_period_s, so a recorder killed
with SIGKILL loses at most that much (`reindex BAG` closes such a bag). Checks that every
UAV's states arrive tick after tick (state_gaps), fetches one that never came again from its
writer's latched history, and counts what stays missing. Ends by itself after the sim
clock's last tick:
  recorder --ros-args -p output_dir:=bags -p mission_name:=default
"""
import datetime
import fnmatch
import math
import os
import signal
import time
from dataclasses import asdict, dataclass

import rclpy
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import ColorRGBA, Float64
from visualization_msgs.msg import Marker, MarkerArray

from swarm_contracts import names
from swarm_contracts.parameters import declare, setting, table
from swarm_contracts.qos import EVENT_QOS, LATCHED_QOS, TICK_QOS
from swarm_contracts.status import ABORTING, BAG_CLOSED, READY, StatusBoard, StatusWriter, node_or_exit, spin_until_shutdown
from swarm_msgs.msg import (
    MissionPlan,
    MissionResult,
    Rollback,
    TargetOutcome,
    Tick,
    TickAck,
    UavLost,
    UavState,
    Waypoint,
)
from uav_agent import state_codec
from uav_agent.ros_io import state_record, state_topic

from .bag import BagError, bag_qos, flush_chunk, message_class, open_writer, swarm_typestore, write_fast
from .colours import subswarm_rgb
from .map_view import MapView
from .outcome import Accounting, plan_routes, result_line, revision_of_plan
from .state_gaps import StateGaps

TOPICS = tuple(names.RECORDED)
# the sim clock's topics, subscribed from the start instead of when discovery shows them: a
# short run's clock can come and go between two polls, and with it its last tick (the end)
PROTOCOL_TOPICS = [(names.TICK, Tick, TICK_QOS), (names.LOST, UavLost, EVENT_QOS),
                   (names.ROLLBACK, Rollback, EVENT_QOS)]
@dataclass(frozen=True)
class RecorderSettings:
    """The recorder's parameters, the one home of their defaults."""
    output_dir: str = setting("bags", "directory the bag folder is created in")
    bag_name: str = setting("", "bag folder name (default: <UTC timestamp>_<mission_name>)")
    mission_name: str = setting("mission", "mission name, part of the bag name and its metadata")
    topics: tuple = setting(TOPICS, "topic name patterns to record (fnmatch)")
    flush_period_s: float = setting(1.0, "close an MCAP chunk at least this often, seconds")
    marker_period_s: float = setting(2.0, "write UAV markers and sub-swarm fixes into the bag every this many "
                                          "seconds of sim time")
    formation_file: str = setting("", "formation parameter file to embed in the bag's metadata (empty: none)")
    stop_after_end: bool = setting(True, "close the bag and exit after the sim clock's last tick")


PARAMETERS = table(RecorderSettings)
# a state the recorder never got is fetched again from its writer's latched history (a new
# reader gets all of it); a reader that brought none of the wanted ones is replaced, thrice
REPAIR_WAIT_S = 3.0
REPAIR_ATTEMPTS = 3
# after the last tick a UAV whose latest state is neither its last nor the final tick's has its
# tail still on its way (a lost sample holds back the ones after it until its writer resends
# it): the bag stays open this long for it
TAIL_WAIT_S = 10.0
# the bag closes when no message came for this long and in at least two flushes: a stall of the
# whole process (a loaded machine) would look like quiet to a clock alone
QUIET_S = 2.0
# the messages a topic's reader keeps while the recorder lags (KEEP_LAST: KEEP_ALL would let a
# busy recorder throttle the swarm); /swarm/ack carries every UAV's acks on one topic, so it
# gets the depth of many (a replay at rate 400 of the nevada bag lost up to a third of its
# 15,498 acks in a queue of 5000)
QUEUE_DEPTH = 5000
SHARED_QUEUE_DEPTH = {names.ACK: 100_000}
REPAIR_QOS = QoSProfile(depth=QUEUE_DEPTH, durability=DurabilityPolicy.TRANSIENT_LOCAL, reliability=ReliabilityPolicy.RELIABLE)


@dataclass
class Repair:
    """A second reader of one UAV's state topic, fetching states its first one missed."""
    subscription: object
    topic: str
    started: float                  # monotonic s
    attempts: int
    replayed: int = 0               # states its replay brought, and their tick range
    lowest: int = -1
    highest: int = -1


def colour(subswarm, alpha=1.0):
    """Sub-swarm `subswarm`'s colour (colours.py, as the report and the Foxglove layout draw it)."""
    r, g, b = subswarm_rgb(subswarm)
    return ColorRGBA(r=r, g=g, b=b, a=alpha)


class Recorder(Node):
    def __init__(self):
        super().__init__(names.RECORDER)
        p = asdict(declare(self, RecorderSettings))
        name = p["bag_name"] or (datetime.datetime.now(datetime.UTC).strftime("%Y%m%dT%H%M%SZ")
                                 + f"_{p['mission_name']}")
        self.path = os.path.abspath(os.path.join(p["output_dir"], name))
        os.makedirs(p["output_dir"], exist_ok=True)
        self.store = swarm_typestore()
        self.writer = open_writer(self.path)
        self.writer.set_custom_data("mission_name", p["mission_name"])
        if p["formation_file"]:
            with open(p["formation_file"]) as handle:
                self.writer.set_custom_data("formation_yaml", handle.read())
        self.patterns = list(p["topics"])
        self.flush_period = p["flush_period_s"]
        self.stop_after_end = p["stop_after_end"]
        self.connections = {}
        self.subscriptions_by_topic = {}
        self.counts = {}
        self.ended_at = None
        self.last_message = time.monotonic()
        self.taken = 0                  # messages taken, and how many at the last flush
        self.taken_at_flush = 0
        self.quiet_flushes = 0          # flushes in a row with no message taken since the one before
        self.closed = False
        self.mission_name = p["mission_name"]
        self.accounting = None          # from the plan on: the mission's outcome, state by state
        self.tot = ((), math.nan)       # the plan's time on target (targets, time)
        self.step_s = None
        if p["formation_file"]:         # the step, for states that come before the first tick
            from uav_agent.formation import load_formation
            self.step_s = load_formation(p["formation_file"]).simTimeInterval
        self.sim_now_ns = 0             # the latest tick's sim time: the log time of untimed messages
        self.marker_period_s = p["marker_period_s"]
        self.marker_states = {}         # marker tick -> {uav: (epoch, raw state)}: the states drawn
        self.latest_states = {}         # uav -> (tick, epoch, raw state): the last marker, at the last tick
        self.lost_uavs = set()          # declared lost (/swarm/lost): not drawn at the last tick
        self.map_view = None            # from a georeferenced plan on: fixes and GeoJSON for the Map panel
        self.last_tick = 0
        self.gaps = StateGaps()         # states that never arrived, and those fetched again
        self.repairs = {}               # uav -> Repair (its second reader, while states are wanted)
        # /mission/result is this node's own: written into the bag directly, not recorded back
        self.result_pub = self.create_publisher(MissionResult, names.RESULT, LATCHED_QOS)
        self.subscriptions_by_topic[names.RESULT] = None
        for topic, msg_class, offered in PROTOCOL_TOPICS:
            self._record(topic, msg_class, offered)
        self.create_timer(0.5, self.discover)
        self.create_timer(self.flush_period, self.flush)
        self.discover()
        self.status = StatusWriter(self)
        self.board = StatusBoard(self)      # the launcher's reason, when it stops the mission early
        self.status.send(READY, bag=self.path)
        self.get_logger().info(f"recording to {self.path}")

    # --- topics -------------------------------------------------------------------------------
    def discover(self):
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subscriptions_by_topic or not any(fnmatch.fnmatch(topic, p) for p in self.patterns):
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers or len(types) != 1:
                continue
            offered = publishers[0].qos_profile
            volatile = any(i.qos_profile.durability == DurabilityPolicy.VOLATILE for i in publishers)
            best_effort = any(i.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for i in publishers)
            qos = QoSProfile(depth=SHARED_QUEUE_DEPTH.get(topic, QUEUE_DEPTH),
                             durability=DurabilityPolicy.VOLATILE if volatile else DurabilityPolicy.TRANSIENT_LOCAL,
                             reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE)
            type_name = types[0]
            try:
                msg_class = message_class(type_name)
            except (KeyError, ImportError, AttributeError, ValueError) as exc:
                self.get_logger().warning(f"not recording {topic} ({type_name}): {exc}")
                self.subscriptions_by_topic[topic] = None
                continue
            self._record(topic, msg_class, offered, qos)

    def _record(self, topic, msg_class, offered, qos=None):
        """A bag connection and a raw subscription for `topic`; qos: the subscription's (default:
        reliable, volatile and deep, which matches any reliable publisher: subscribed from the
        start, it has nothing to catch up on)."""
        qos = qos or QoSProfile(depth=SHARED_QUEUE_DEPTH.get(topic, QUEUE_DEPTH), durability=DurabilityPolicy.VOLATILE,
                                reliability=ReliabilityPolicy.RELIABLE)
        type_name = f"{msg_class.__module__.split('.')[0]}/msg/{msg_class.__name__}"
        self.connections[topic] = self.writer.add_connection(
            topic, type_name, typestore=self.store, offered_qos_profiles=[bag_qos(offered)])
        self.subscriptions_by_topic[topic] = self.create_subscription(
            msg_class, topic, lambda data, t=topic: self.on_message(t, data), qos, raw=True)

    def _sim_ns(self, tick) -> int:
        return state_codec.stamp_ns(tick, self.step_s) if self.step_s else 0

    def on_message(self, topic, data):
        if self.closed:
            return
        self.last_message = time.monotonic()
        self.taken += 1
        if names.is_state_topic(topic):
            uav, tick, epoch, mode = self._account(data)
            self._write(topic, data, self._sim_ns(tick))
            self._keep_for_markers(uav, tick, epoch, data)
            self.gaps.observe(uav, tick, epoch, last=mode in (UavState.MODE_FINISHED, UavState.MODE_LOST))
            if self.gaps.missing(uav) and uav not in self.repairs:
                self._repair(uav, topic)
            return
        if topic == names.TICK:
            tick = deserialize_message(data, Tick)
            self.step_s, self.last_tick = tick.step_s, max(self.last_tick, tick.tick)
            self.sim_now_ns = max(self.sim_now_ns, self._sim_ns(tick.tick))
            self._write(topic, data, self._sim_ns(tick.tick))
            self.gaps.tick(tick.tick, tick.epoch)
            for uav in self.gaps.uavs_missing():
                if uav not in self.repairs:
                    self._repair(uav, state_topic(uav))
            if tick.window == 0:
                self.ended_at = time.monotonic()
            return
        if topic == names.ACK:
            self._write(topic, data, self._sim_ns(deserialize_message(data, TickAck).tick))
            return
        if topic == names.CLOCK:
            clock = deserialize_message(data, Clock).clock
            self._write(topic, data, clock.sec * 10 ** 9 + clock.nanosec)
            return
        self._write(topic, data, self.sim_now_ns)
        if topic == names.PLAN:
            plan = deserialize_message(data, MissionPlan)
            # scored by the plan's own target radius, the mission's (MissionPlan.target_radius_m)
            self.accounting = Accounting(plan_routes(plan), plan.target_radius_m)
            self.tot = (tuple(plan.tot_targets), plan.tot_time_s)
            self._write_synthetic(names.ROUTE_MARKERS, route_markers(plan), latched=True)
            self.map_view = MapView.of_plan(plan)
            self._write_geojson(plan)
        elif topic == names.REVISIONS and self.accounting is not None:
            revision = deserialize_message(data, MissionPlan)
            self.accounting.revise(*revision_of_plan(revision))
            self._write_synthetic(names.ROUTE_MARKERS, route_markers(revision), latched=True)   # the routes in force
            self._write_geojson(revision)
        elif topic == names.LOST:
            lost = deserialize_message(data, UavLost)
            self.lost_uavs.add(lost.uav_id)
            if self.accounting is not None:
                self.accounting.declare_lost(lost.uav_id, lost.cause)

    def _account(self, data):
        uav, tick, epoch, x, y, _, _, subswarm, _, mode = state_record(data)
        if self.accounting is not None:
            self.accounting.observe(uav, subswarm, tick, epoch, x, y, mode)
        return uav, tick, epoch, mode

    # --- states that never arrived -------------------------------------------------------------
    def _repair(self, uav, topic, attempts=0):
        """A second reader of `topic`: its writer replays its history to it, and the wanted
        states of that replay go into the bag (the first reader goes on as before)."""
        sub = self.create_subscription(UavState, topic, lambda data, u=uav: self.on_repaired(u, data),
                                       REPAIR_QOS, raw=True)
        self.repairs[uav] = Repair(sub, topic, time.monotonic(), attempts + 1)

    def on_repaired(self, uav, data):
        if self.closed:
            return
        _, tick, epoch = state_record(data)[:3]
        repair = self.repairs.get(uav)
        if repair is not None:
            repair.replayed += 1
            repair.lowest = tick if repair.lowest < 0 else min(repair.lowest, tick)
            repair.highest = max(repair.highest, tick)
        if self.gaps.fill(uav, tick, epoch):
            self._write(repair.topic if repair else state_topic(uav), data, self._sim_ns(tick))
            self._account(data)
            self._keep_for_markers(uav, tick, epoch, data)

    def check_repairs(self):
        now = time.monotonic()
        for uav, repair in list(self.repairs.items()):
            wanted = self.gaps.missing(uav)
            if wanted and now - repair.started < REPAIR_WAIT_S:
                continue
            self.destroy_subscription(repair.subscription)
            del self.repairs[uav]
            if wanted and repair.attempts < REPAIR_ATTEMPTS:
                self._repair(uav, repair.topic, repair.attempts)
            elif wanted:
                ticks = self.gaps.abandon(uav)
                brought = (f"{repair.replayed} states, ticks {repair.lowest}-{repair.highest}"
                           if repair.replayed else "nothing")
                self.get_logger().warning(f"UAV {uav}: {len(ticks)} states never recorded (ticks {ticks[0]}-{ticks[-1]}): "
                                          f"not in its writer's history any more (its replay brought {brought})")

    def write_result(self, aborted=""):
        """The mission's outcome (INCOMPLETE with the reason when `aborted`) written into the
        bag; the message, to latch on /mission/result, or None before a plan came."""
        if self.accounting is None or self.step_s is None:
            return None
        result = self.accounting.result(self.step_s, *self.tot, aborted=aborted)
        fields = {k: v for k, v in result.items() if k != "targets"}
        msg = MissionResult(mission_name=self.mission_name, targets=[TargetOutcome(**t) for t in result["targets"]],
                            **fields)
        msg.header.frame_id = names.MAP_FRAME
        stamp = state_codec.stamp_ns(self.last_tick, self.step_s)
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, 10 ** 9)
        self._write_synthetic(names.RESULT, msg, latched=True, msgtype="swarm_msgs/msg/MissionResult",
                              stamp=stamp)
        self.get_logger().info(f"mission result: {result_line(result)}")
        return msg

    def _write(self, topic, data, stamp):
        write_fast(self.writer, self.connections[topic], int(stamp), data)
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def _write_synthetic(self, topic, msg, latched=False, msgtype="visualization_msgs/msg/MarkerArray", stamp=None):
        if topic not in self.connections:
            qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
            self.connections[topic] = self.writer.add_connection(
                topic, msgtype, typestore=self.store,
                offered_qos_profiles=[bag_qos(qos)])
        self._write(topic, serialize_message(msg), self.sim_now_ns if stamp is None else stamp)

    def _write_geojson(self, plan):
        if self.map_view is not None:
            self._write_synthetic(names.MISSION_GEOJSON, self.map_view.geojson(plan), latched=True,
                                  msgtype="foxglove_msgs/msg/GeoJSON")

    def _keep_for_markers(self, uav, tick, epoch, data):
        """Keep a state of a marker tick (every marker_period_s of sim time), the latest epoch's."""
        if (tick, epoch) >= self.latest_states.get(uav, (-1, -1, b""))[:2]:
            self.latest_states[uav] = (tick, epoch, bytes(data))
        if not self.step_s:
            return
        every = max(1, int(round(self.marker_period_s / self.step_s)))
        if tick % every == 0:
            kept = self.marker_states.setdefault(tick, {})
            if uav not in kept or epoch >= kept[uav][0]:
                kept[uav] = (epoch, bytes(data))

    def write_uav_markers(self):
        """/swarm/markers (and the neighbourhood size, and on a map each sub-swarm's fix) at
        every marker tick, from the states of that tick, at its sim time; and at the last tick,
        from each UAV's last state, so that no UAV home or lost stays drawn."""
        frames = {tick: [d for _, d in kept.values()] for tick, kept in self.marker_states.items()}
        if self.latest_states and self.last_tick not in frames:
            frames[self.last_tick] = [d for u, (_, _, d) in self.latest_states.items() if u not in self.lost_uavs]
        for tick in sorted(frames):
            states = [deserialize_message(d, UavState) for d in frames[tick]]
            flying = [s for s in states if s.mode not in (UavState.MODE_FINISHED, UavState.MODE_LOST)]
            if not states:
                continue
            stamp_ns = self._sim_ns(tick)
            stamp = Time(sec=stamp_ns // 10 ** 9, nanosec=stamp_ns % 10 ** 9)
            self._write_synthetic(names.UAV_MARKERS, uav_markers(flying, stamp), stamp=stamp_ns)
            if flying:
                size = Float64(data=sum(len(s.neighbours) for s in flying) / len(flying))
                self._write_synthetic(names.NEIGHBOURHOOD_SIZE, size, msgtype="std_msgs/msg/Float64", stamp=stamp_ns)
            if self.map_view is not None:
                for sub, fix in self.map_view.fixes(flying, stamp):
                    self._write_synthetic(names.subswarm_fix_topic(sub), fix, msgtype="sensor_msgs/msg/NavSatFix",
                                          stamp=stamp_ns)
        self.marker_states = {}

    def flush(self):
        if self.closed:
            return
        flush_chunk(self.writer)
        self.check_repairs()
        self.quiet_flushes = self.quiet_flushes + 1 if self.taken == self.taken_at_flush else 0
        self.taken_at_flush = self.taken
        # after the last tick, close once the other topics' queues have run dry too, every
        # state that never arrived was fetched again or given up on, and every UAV's tail came
        now = time.monotonic()
        if (not self.stop_after_end or not self.ended_at or now - self.last_message <= QUIET_S
                or self.quiet_flushes < 2 or self.repairs):
            return
        waiting = self.gaps.unfinished(self.last_tick, self.lost_uavs)
        if waiting and now - self.ended_at < TAIL_WAIT_S:
            return
        if waiting:
            self.get_logger().warning(
                f"UAVs {waiting}: their last states never arrived (latest ticks "
                f"{[self.gaps.last[u][1] for u in waiting]}, the clock's last {self.last_tick})")
        self.close()

    def abort_reason(self, stopped_by="") -> str:
        """Why the bag closes before the sim clock's end ("" when it ended): the launcher's
        reason if it said one (/process_status), else what stopped this recorder."""
        if self.ended_at is not None:
            return ""
        said = self.board.get(names.LAUNCHER, ABORTING)
        why = said["reason"] if said else (stopped_by or "stopped")
        return f"{why}, at sim {self.sim_now_ns / 1e9:.0f} s (tick {self.last_tick})"

    def close(self, stopped_by=""):
        """Close the bag, whatever stopped the mission: its markers, its result (INCOMPLETE with
        the reason when the clock had not ended) and its footer and metadata written first;
        then, while the node's context lives, the result latched and the closed bag told."""
        if self.closed:
            return
        self.closed = True
        aborted = self.abort_reason(stopped_by)
        msg = None
        try:
            self.write_uav_markers()
            msg = self.write_result(aborted)
        finally:
            self.writer.close()
        total = sum(self.counts.values())
        g = self.gaps
        self.get_logger().info(f"bag closed: {self.path} ({total} messages on {len(self.counts)} topics; "
                               f"states never recorded: {g.missing() + g.abandoned}, "
                               f"of {g.found} missed at first, {g.filled} fetched again)"
                               + (f"; the mission stopped early: {aborted}" if aborted else ""))
        if not self.context.ok():
            return
        if msg is not None:
            self.result_pub.publish(msg)
        # a bag closed after the launcher left (a mission stopped early) has no reader to wait for
        self.status.send_last(BAG_CLOSED, readers_matched_only=aborted != "", bag=self.path, messages=total,
                              topics=len(self.counts), states_never_recorded=g.missing() + g.abandoned,
                              missed_at_first=g.found, fetched_again=g.filled, aborted=aborted)


def route_markers(plan: MissionPlan) -> MarkerArray:
    """Routes, targets and the depot at the routes' altitude (their waypoints' z, above the
    terrain), not at z = 0 under it."""
    out = MarkerArray()
    altitude = {}
    for route in plan.routes:
        for w in route.waypoints:
            if w.target_id != Waypoint.TARGET_NONE:
                altitude[w.target_id] = w.position.z
    for i, route in enumerate(plan.routes):
        line = Marker(type=Marker.LINE_STRIP, action=Marker.ADD, ns="routes", id=i)
        line.header = plan.header
        line.scale.x = 120.0
        line.color = colour(i)
        line.points = [Point(x=w.position.x, y=w.position.y, z=w.position.z) for w in route.waypoints]
        line.pose.orientation.w = 1.0
        out.markers.append(line)
    for i, target in enumerate(plan.targets):
        sphere = Marker(type=Marker.SPHERE, action=Marker.ADD, ns="targets", id=i)
        sphere.header = plan.header
        sphere.pose.position = Point(x=target.x, y=target.y, z=altitude.get(i, target.z))
        sphere.pose.orientation.w = 1.0
        sphere.scale.x = sphere.scale.y = sphere.scale.z = 600.0
        sphere.color = ColorRGBA(r=1.0, g=0.85, b=0.0, a=0.9)
        out.markers.append(sphere)
    depot = Marker(type=Marker.CUBE, action=Marker.ADD, ns="depot", id=0)
    depot.header = plan.header
    first = plan.routes[0].waypoints[0].position.z if plan.routes and plan.routes[0].waypoints else plan.depot.z
    depot.pose.position = Point(x=plan.depot.x, y=plan.depot.y, z=first)
    depot.pose.orientation.w = 1.0
    depot.scale.x = depot.scale.y = depot.scale.z = 800.0
    depot.color = ColorRGBA(r=1.0, g=1.0, b=1.0, a=0.9)
    out.markers.append(depot)
    return out


def uav_markers(states, stamp) -> MarkerArray:
    """One sphere list per sub-swarm of the UAVs still flying, after a DELETEALL: a viewer
    drops the spheres of sub-swarms that finished or were lost."""
    clear = Marker(action=Marker.DELETEALL, ns="uavs")
    clear.header.frame_id = "map"
    clear.header.stamp = stamp
    out = MarkerArray(markers=[clear])
    groups = {}
    for s in states:
        if s.mode not in (UavState.MODE_FINISHED, UavState.MODE_LOST):
            groups.setdefault(s.subswarm_id, []).append(s)
    for sub, members in sorted(groups.items()):
        m = Marker(type=Marker.SPHERE_LIST, action=Marker.ADD, ns="uavs", id=int(sub))
        m.header.frame_id = "map"
        m.header.stamp = stamp
        m.pose.orientation.w = 1.0
        m.scale.x = m.scale.y = m.scale.z = 60.0
        m.color = colour(int(sub))
        m.points = [Point(x=s.position.x, y=s.position.y, z=s.position.z) for s in members]
        out.markers.append(m)
    return out


def main(args=None):
    # SIGINT and SIGTERM (the launcher stopping the mission, or killed: its children get
    # SIGTERM) are taken between callbacks, never inside a bag write, and the bag closed
    node = node_or_exit(names.RECORDER, Recorder, (BagError, OSError), args, own_signals=True)
    stopped = []
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, lambda number, frame: stopped.append(signal.Signals(number).name))
    # a mission's state topics deliver thousands of messages per warp window: spin_once's
    # per-call wait set falls behind where the events executor keeps up
    executor = EventsExecutor()
    executor.add_node(node)

    def spin():
        while rclpy.ok() and not node.closed and not stopped:
            executor.spin_once(timeout_sec=0.2)

    def close():
        node.close(f"the recorder was sent {stopped[0]}" if stopped else "")
        executor.shutdown()
    spin_until_shutdown(node, spin, close)


if __name__ == "__main__":
    main()
