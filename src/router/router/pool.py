"""Client side of the planner pool: discovery, dispatch, time-outs and re-dispatch.

Planners announce themselves on /planner_pool/announce (transient local). The pool keeps
one goal in flight per planner and hands the next job to whichever planner finishes
first (thesis figure 3.18). A goal that is rejected, aborted for being busy, times out,
or whose planner announces shutdown or vanishes from the graph goes back to the queue,
so no job is lost while at least one planner lives."""
from dataclasses import dataclass
import time

import rclpy
from rclpy.action import ActionClient
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from swarm_msgs.action import PlanTriplet
from swarm_msgs.msg import PlannerAnnounce

from .dispatch import Dispatcher, Outcome, Slot, Stats

ANNOUNCE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)


@dataclass
class Planner:
    """A planner's ROS side (its state for the dispatch policy is a dispatch.Slot)."""
    name: str
    action_name: str
    client: ActionClient
    terrain_hash: str = ""
    settings_hash: str = ""
    turn_limit: float = 0.0         # rad, the vehicle the pool plans for (same in every planner:
    min_leg_m: float = 0.0          # the settings hash covers it)

    @property
    def identity(self):
        """What decides this planner's results besides the goal (plan.pool_identity)."""
        return self.terrain_hash, self.settings_hash


OUTCOME_OF_CODE = {PlanTriplet.Result.CODE_SOLVED: Outcome.SOLVED,
                   PlanTriplet.Result.CODE_BUSY: Outcome.BUSY,
                   PlanTriplet.Result.CODE_BAD_GOAL: Outcome.BAD_GOAL,
                   PlanTriplet.Result.CODE_CANCELED: Outcome.LOST}


def outcome_of(result) -> Outcome:
    if result is None:
        return Outcome.LOST
    if result.success:
        return Outcome.SOLVED
    return OUTCOME_OF_CODE.get(result.code, Outcome.LOST)


class PlannerPool:
    def __init__(self, node, goal_timeout=60.0, executor=None):
        self.node = node
        # the pool processes about one feedback message per planner generation: a fast
        # executor matters (rclpy's EventsExecutor dispatches far cheaper than spin_once)
        self.spin_once = executor.spin_once if executor is not None else (
            lambda timeout_sec: rclpy.spin_once(node, timeout_sec=timeout_sec))
        self.goal_timeout = goal_timeout
        self.planners = {}
        self.slots = {}                 # name -> dispatch.Slot, the policy's view
        self.stats = Stats()
        self.identity = None            # once set, planners announcing another one are not used
        node.create_subscription(PlannerAnnounce, "/planner_pool/announce", self._on_announce, ANNOUNCE_QOS)

    def _on_announce(self, msg):
        slot = self.slots.get(msg.name)
        if msg.state == PlannerAnnounce.STATE_SHUTDOWN:
            if slot:
                slot.alive = False
            return
        if slot is None or not slot.alive:
            if self.identity is not None and (msg.terrain_hash, msg.settings_hash) != self.identity:
                self.node.get_logger().error(
                    f"pool: not using {msg.name}: its terrain/settings hashes {msg.terrain_hash[:12]}/"
                    f"{msg.settings_hash} differ from the pool's {self.identity[0][:12]}/{self.identity[1]}")
                return
            client = ActionClient(self.node, PlanTriplet, msg.action_name)
            self.planners[msg.name] = Planner(msg.name, msg.action_name, client, terrain_hash=msg.terrain_hash,
                                              settings_hash=msg.settings_hash, turn_limit=msg.turn_limit,
                                              min_leg_m=msg.min_leg_m)
            self.slots[msg.name] = Slot(msg.name)
            self.node.get_logger().info(f"pool: found {msg.name} ({msg.action_name}) on {msg.host}")

    def _ready(self, name) -> bool:
        return self.planners[name].client.server_is_ready()

    def ready_count(self) -> int:
        return len([n for n, s in self.slots.items() if s.alive and self._ready(n)])

    def wait_for_planners(self, count, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            ready = self.ready_count()
            if ready >= count:
                return ready
            self.spin_once(timeout_sec=0.1)
        return self.ready_count()

    def solve(self, jobs, progress=None, deadline_s=None, prefetch=None):
        """Solve every job: a dict key -> PlanTriplet.Goal. Returns key -> Result for the
        jobs that succeeded, and key -> message for those the planners refused as bad.
        Dispatch happens in the future callbacks, so a planner that finishes gets its next
        job at once, without waiting for a polling round. `prefetch()` may return a
        speculative (key, goal) for a planner that would otherwise idle while the last
        jobs finish (thesis figure 3.17); its result is returned too."""
        self._goals = dict(jobs)

        def next_prefetch():
            extra = prefetch() if prefetch is not None else None
            if extra is None:
                return None
            self._goals[extra[0]] = extra[1]
            return extra[0]
        self._policy = Dispatcher(jobs, self.slots, self.goal_timeout,
                                  next_prefetch if prefetch else None, self.stats)
        start = time.monotonic()
        last_report = start
        self._dispatch()
        while not self._policy.done:
            now = time.monotonic()
            if deadline_s is not None and now - start > deadline_s:
                raise TimeoutError(f"pool: {len(self._policy.queue)} jobs still queued after {deadline_s:.0f} s")
            for name, key, why in self._policy.reap(self._ready, now):
                self.node.get_logger().warn(f"pool: {name} {why}; re-dispatching job {key}")
            self._dispatch()
            self.spin_once(timeout_sec=0.05)
            if progress and now - last_report > 1.0:
                progress(len(self._policy.results), len(self._policy.queue), self._policy.in_flight())
                last_report = now
        return self._policy.results, self._policy.errors

    def _dispatch(self):
        for name, key in self._policy.assignments(self._ready, time.monotonic()):
            sent = self.planners[name].client.send_goal_async(self._goals[key])
            sent.add_done_callback(lambda future, n=name, k=key: self._on_goal_response(n, k, future))

    def _on_goal_response(self, name, key, future):
        if not self._policy.current(name, key):
            return                                  # re-dispatched meanwhile
        goal_handle = future.result()
        if goal_handle is None or not goal_handle.accepted:
            self._policy.rejected(name, key)
            self._dispatch()
            return
        self._policy.accepted(name, key)
        goal_handle.get_result_async().add_done_callback(lambda f, n=name, k=key: self._on_result(n, k, f))

    def _on_result(self, name, key, future):
        response = future.result()
        result = response.result if response else None
        outcome = outcome_of(result)
        self._policy.finished(name, key, outcome, result.message if outcome is Outcome.BAD_GOAL else result)
        self._dispatch()
