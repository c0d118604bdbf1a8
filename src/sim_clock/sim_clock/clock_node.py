"""sim_clock node: drives the swarm's simulated time.

Publishes /clock (rosgraph_msgs/Clock, for use_sim_time) and /swarm/tick (latched); takes
every live agent's /swarm/ack before it advances; declares an agent lost when its ack does not
come within ack_timeout_s (publishes /swarm/lost; the swarm goes on without it). Schedules:
`lockstep` (conservative, one step per tick) or `warp` (optimistic windows, rollback on
/swarm/rollback to the step where an agent had to sync). The last tick has window 0: the
simulation is over. The formation parameters simTimeInterval, syncPeriod, syncDuration and
NumInitUavs come from config/formation.yaml:
  sim_clock --ros-args --params-file config/formation.yaml -p schedule:=warp -p duration_s:=300
"""
import json
import sys
import time
from dataclasses import fields

import rclpy
from builtin_interfaces.msg import Time
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from swarm_contracts import names
from swarm_contracts.exits import EXIT_FAILED, EXIT_OK
from swarm_contracts.qos import CLOCK_QOS, EVENT_QOS, TICK_QOS, ack_qos
from swarm_contracts.schedules import WARP as WARP_SCHEDULE
from swarm_contracts.status import READY, SIMULATION_ENDED, StatusWriter, node_or_exit, spin_until_shutdown
from swarm_msgs.msg import Checkpoint, CheckpointRequest, Rollback, Tick, TickAck, UavLost

from .protocol import (
    DEFAULT_MAX_WINDOW,
    FLAG_WAITING,
    MAX_WINDOW_STEPS,
    MODE_NAMES,
    Simulation,
    SyncTiming,
    cuts_window,
    heard_within,
    lost_at_timeout,
    stamp_ns,
    steps,
)
from .schedule import Ack, Schedule

PARAMETERS = {
    # the formation's timing (config/formation.yaml): defaults and checks from SyncTiming
    **{f.name: (f.default, f"formation: {SyncTiming.TEXT[f.name]}") for f in fields(SyncTiming)},
    # the mission's simulation section: defaults and checks from Simulation
    **{f.name: (f.default, f"simulation: {Simulation.TEXT[f.name]}") for f in fields(Simulation)},
    "num_uavs": (0, "agents to wait for (0: NumInitUavs)"),
    "max_window": (DEFAULT_MAX_WINDOW, "longest optimistic window, steps (the agent hosts' max_window must be "
                                       "at least this)"),
    "ack_timeout_s": (10.0, "wall seconds to wait for an ack before declaring the agent lost"),
    "start_timeout_s": (300.0, "wall seconds to wait for every agent's ready ack"),
    "checkpoints": (False, "adaptive missions: at every scheduled sync ask the router's monitor "
                           "(/mission/checkpoint_request) and grant only after its verdict (/mission/checkpoint)"),
    "checkpoint_timeout_s": (120.0, "wall seconds to wait for a verdict; then the swarm flies on with the plan in force"),
    "min_tick_readers": (0, "start only once /swarm/tick has this many readers matched (agent hosts + recorder): "
                            "a reader matched after a short run ended would miss all of it"),
}

LOSS_REASONS = {UavLost.CAUSE_THREAT: "shot down by a threat", UavLost.CAUSE_EVENT: "lost (mission event)"}


class ClockError(ValueError):
    pass


class SimClock(Node):
    def __init__(self):
        super().__init__("sim_clock")
        for key, (default, text) in PARAMETERS.items():
            self.declare_parameter(key, default, ParameterDescriptor(description=text))
        p = {key: self.get_parameter(key).value for key in PARAMETERS}
        for key, what in [*SyncTiming(*(p[f.name] for f in fields(SyncTiming))).problems(),
                          *Simulation(p["schedule"], p["duration_s"]).problems()]:
            raise ClockError(f"{key}={p[key]}: {what}")
        for key in ("ack_timeout_s", "start_timeout_s", "checkpoint_timeout_s"):
            if p[key] <= 0:
                raise ClockError(f"{key}={p[key]}: must be positive")
        if not 1 <= p["max_window"] <= MAX_WINDOW_STEPS:
            raise ClockError(f"max_window={p['max_window']}: must be 1 to {MAX_WINDOW_STEPS} steps "
                             "(agents drop states further ahead than that as bogus)")
        self.step_s = p["simTimeInterval"]
        self.num_uavs = p["num_uavs"] or p["NumInitUavs"]
        self.schedule = Schedule(steps(p["syncPeriod"], self.step_s),
                                 steps(p["syncDuration"], self.step_s),
                                 steps(p["duration_s"], self.step_s), p["schedule"] == WARP_SCHEDULE,
                                 p["max_window"])
        self.ack_timeout = p["ack_timeout_s"]
        self.start_timeout = p["start_timeout_s"]
        self.min_tick_readers = p["min_tick_readers"]
        self.status = StatusWriter(self)
        self.clock_pub = self.create_publisher(Clock, names.CLOCK, CLOCK_QOS)
        self.tick_pub = self.create_publisher(Tick, names.TICK, TICK_QOS)
        self.rollback_pub = self.create_publisher(Rollback, names.ROLLBACK, EVENT_QOS)
        self.lost_pub = self.create_publisher(UavLost, names.LOST, EVENT_QOS)
        self.create_subscription(TickAck, names.ACK, self.on_ack, ack_qos(self.num_uavs))
        # checkpoints (adaptive missions): the grant of a checkpoint tick waits for the router
        self.checkpoints = p["checkpoints"]
        self.checkpoint_timeout = p["checkpoint_timeout_s"]
        self.checked = 0                    # last checkpoint tick judged
        self.awaiting = None                # (tick, wall time asked) while a verdict is due
        self.plan_revision = 0
        if self.checkpoints:
            self.request_pub = self.create_publisher(CheckpointRequest, names.CHECKPOINT_REQUEST, EVENT_QOS)
            self.create_subscription(Checkpoint, names.CHECKPOINT, self.on_checkpoint, EVENT_QOS)
        self.ready = {}
        self.acks = {}
        self.grant = None
        self.lost = []
        self.started = time.monotonic()
        self.started_unix = None                  # wall-clock time of the first tick
        self.run_started = None
        self.grant_started = None
        self.heard_waiting = {}             # agent -> when it last said it waits for states
        self.wall_per_mode = {name: 0.0 for name in MODE_NAMES.values()}
        self.finished = False
        self.last_report = time.monotonic()
        self.create_timer(0.25, self.on_timer)
        self.get_logger().info(f"waiting for {self.num_uavs} agents ({p['schedule']}, "
                               f"{p['duration_s']:.0f} s of sim time at {self.step_s} s/step)")
        self.status.send(READY, num_uavs=self.num_uavs, schedule=p["schedule"], duration_s=p["duration_s"],
                         step_s=self.step_s)

    # --- acks -------------------------------------------------------------------------------
    def on_ack(self, msg: TickAck):
        if self.grant is None:
            if msg.tick == 0 and msg.epoch == 0 and msg.uav_id < self.num_uavs:
                self.ready[msg.uav_id] = msg
                if self._can_start():
                    self._start()
            return
        g = self.grant
        if msg.flags & FLAG_WAITING:
            if msg.epoch == g.epoch and msg.uav_id in self.schedule.live:
                self.heard_waiting[msg.uav_id] = time.monotonic()
            return
        if (msg.epoch != g.epoch or msg.tick <= g.tick or msg.uav_id not in self.schedule.live):
            return                                  # stale: an older grant or epoch
        self.acks[msg.uav_id] = Ack(int(msg.tick), int(msg.flags), int(msg.turns_passed))
        if len(self.acks) == len(self.schedule.live):
            self._complete()

    def on_checkpoint(self, msg: Checkpoint):
        if self.awaiting is None or msg.tick != self.awaiting[0]:
            return                                  # a verdict already taken (history replay) or not asked for
        self.awaiting = None
        for uav, cause in zip(msg.lost_uavs, msg.lost_causes):
            if uav in self.schedule.live:
                self._declare_lost(int(uav), int(msg.tick), LOSS_REASONS.get(int(cause), "lost"), int(cause))
                self.schedule.remove(int(uav))
        self.plan_revision = int(msg.plan_revision)
        self._next()

    def on_timer(self):
        now = time.monotonic()
        if self.finished:
            return
        if self.awaiting is not None:
            if now - self.awaiting[1] > self.checkpoint_timeout:
                self.get_logger().warning(f"no checkpoint verdict for tick {self.awaiting[0]} within "
                                          f"{self.checkpoint_timeout:.0f} s: the swarm flies on with the plan in force")
                self.awaiting = None
                self._next()
            return
        if self.grant is None:
            if self._can_start():
                self._start()
            elif self.ready and now - self.started > self.start_timeout:
                for uav in sorted(set(range(self.num_uavs)) - set(self.ready)):
                    self._declare_lost(uav, 0, f"not ready within {self.start_timeout:.0f} s")
                self._start()
            elif not self.ready and now - self.started > self.start_timeout:
                self.get_logger().error(f"no agent became ready within {self.start_timeout:.0f} s")
                self.finished = True
            return
        if now - self.grant_started > self.ack_timeout:
            missing = lost_at_timeout(sorted(self.schedule.live - set(self.acks)), self.heard_waiting, now,
                                      self.grant_started, self.ack_timeout)
            for uav in missing:
                # one heard waiting was alive: stuck, not gone with its host
                stuck = heard_within(uav, self.heard_waiting, now, self.ack_timeout)
                self._declare_lost(uav, self.grant.tick, f"no ack within {now - self.grant_started:.1f} s"
                                   + (" (it said it waits for its neighbours' states)" if stuck else ""),
                                   UavLost.CAUSE_TIMEOUT if stuck else UavLost.CAUSE_HOST)
                self.schedule.remove(uav)
            if missing and self.schedule.live:
                # the survivors may be waiting for a lost neighbour: restart the step without it
                self.acks = {}
                self._publish_grant(self.schedule.regrant())
            elif missing:
                self._end()
        if now - self.last_report > 5.0:
            self.last_report = now
            self._progress()

    def _declare_lost(self, uav, tick, reason, cause=UavLost.CAUSE_HOST):
        self.lost.append(uav)
        self.lost_pub.publish(UavLost(uav_id=uav, tick=tick, sim_time=self._time(tick), cause=cause, reason=reason))
        self.get_logger().warning(f"UAV {uav} lost at tick {tick}: {reason}")

    # --- the schedule -----------------------------------------------------------------------
    def _can_start(self) -> bool:
        """Every agent ready and every expected tick reader matched."""
        return (not self.finished and self.grant is None and len(self.ready) == self.num_uavs
                and self.tick_pub.get_subscription_count() >= self.min_tick_readers)

    def _start(self):
        for uav, msg in sorted(self.ready.items()):
            self.schedule.add_agent(uav, msg.subswarm_id, msg.turns_passed)
        self.get_logger().info(f"{len(self.ready)} agents ready after "
                               f"{time.monotonic() - self.started:.1f} s; simulation starts")
        self.run_started = time.monotonic()
        self.started_unix = time.time()          # lets a launcher count its start-up
        self._next()

    def _complete(self):
        g = self.grant
        self.wall_per_mode[MODE_NAMES[g.mode]] += time.monotonic() - self.grant_started
        acks, self.acks = self.acks, {}
        stops = {u: a.reached for u, a in acks.items() if cuts_window(a.flags)}
        outcome = self.schedule.complete(acks)
        if outcome.rollback:
            cause = min(stops, key=lambda u: (stops[u], u)) if stops else 0
            self.rollback_pub.publish(Rollback(to_tick=outcome.next_tick, epoch=self.schedule.epoch,
                                               cause_uav_id=cause))
        self._next()

    def _next(self):
        if self.schedule.done:
            self._end()
            return
        tick = self.schedule.tick
        if self.checkpoints and tick > self.checked and tick % self.schedule.sync_period_steps == 0:
            # the same ticks as uav_agent.batch.checkpoint_steps: every schedule starts a grant there
            self.checked = tick
            self.awaiting = (tick, time.monotonic())
            self.request_pub.publish(CheckpointRequest(tick=tick, live=sorted(self.schedule.live)))
            return
        self._publish_grant(self.schedule.grant())

    def _publish_grant(self, g):
        self.grant = g
        self.grant_started = time.monotonic()
        self.heard_waiting = {}
        stamp = self._time(g.tick)
        self.clock_pub.publish(Clock(clock=stamp))
        self.tick_pub.publish(Tick(tick=g.tick, sim_time=stamp, step_s=self.step_s, mode=g.mode,
                                   window=g.window, epoch=g.epoch, removed=g.removed,
                                   plan_revision=self.plan_revision))

    def _end(self):
        s = self.schedule
        self.finished = True
        self.tick_pub.publish(Tick(tick=s.tick, sim_time=self._time(s.tick), step_s=self.step_s,
                                   mode=Tick.MODE_SYNC, window=0, epoch=s.epoch))
        self.clock_pub.publish(Clock(clock=self._time(s.tick)))
        wall = time.monotonic() - self.run_started
        summary = dict(sim_time_s=s.tick * self.step_s, wall_s=round(wall, 3),
                       steps_per_mode={MODE_NAMES[k]: v for k, v in s.steps_per_mode.items()},
                       wall_per_mode_s={k: round(v, 3) for k, v in self.wall_per_mode.items()},
                       rollbacks=s.rollbacks, epoch=s.epoch, step_s=self.step_s, lost=self.lost,
                       live_at_end=len(s.live),
                       started_unix=round(self.started_unix, 3))
        self.get_logger().info("simulation ended: " + json.dumps(summary))
        self.status.send_last(SIMULATION_ENDED, **summary)

    def _progress(self):
        s = self.schedule
        self.get_logger().info(f"sim time {s.tick * self.step_s:.1f} s, {len(s.live)} UAVs live, "
                               f"rollbacks {s.rollbacks}, wall {time.monotonic() - self.run_started:.1f} s")

    def _time(self, tick) -> Time:
        sec, ns = divmod(stamp_ns(tick, self.step_s), 1_000_000_000)
        return Time(sec=sec, nanosec=ns)


def main(args=None):
    node = node_or_exit("sim_clock", SimClock, (ClockError,), args)
    executor = EventsExecutor()
    executor.add_node(node)

    def spin():
        while rclpy.ok() and not node.finished:
            executor.spin_once(timeout_sec=0.5)
        end = time.monotonic() + 1.0                # let the last tick reach the agents
        while rclpy.ok() and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.1)
    spin_until_shutdown(node, spin, executor.shutdown)
    sys.exit(EXIT_OK if node.schedule.tick > 0 else EXIT_FAILED)


if __name__ == "__main__":
    main()
