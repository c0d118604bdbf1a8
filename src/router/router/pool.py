"""Client side of the planner pool: discovery, dispatch, time-outs and re-dispatch.

Planners announce themselves on /planner_pool/announce (transient local). The pool keeps
one goal in flight per planner and hands the next job to whichever planner finishes
first (thesis figure 3.18). A goal that is rejected, aborted for being busy, times out,
or whose planner announces shutdown or vanishes from the graph goes back to the queue,
so no job is lost while at least one planner lives."""
from dataclasses import dataclass, field
import time

import rclpy
from rclpy.action import ActionClient
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from swarm_msgs.action import PlanTriplet
from swarm_msgs.msg import PlannerAnnounce

ANNOUNCE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)


@dataclass
class Planner:
    name: str
    action_name: str
    client: ActionClient
    job: object = None              # key of the job in flight
    sent_at: float = 0.0
    terrain_hash: str = ""
    handle: object = None           # future of the goal handle
    result: object = None           # future of the result
    alive: bool = True
    done: int = 0


@dataclass
class PoolStats:
    dispatched: int = 0
    solved: int = 0
    redispatched: int = 0
    failed: int = 0
    prefetched: int = 0
    per_planner: dict = field(default_factory=dict)


class PlannerPool:
    def __init__(self, node, goal_timeout=60.0, executor=None):
        self.node = node
        # the pool processes about one feedback message per planner generation: a fast
        # executor matters (rclpy's EventsExecutor dispatches far cheaper than spin_once)
        self.spin_once = executor.spin_once if executor is not None else (
            lambda timeout_sec: rclpy.spin_once(node, timeout_sec=timeout_sec))
        self.goal_timeout = goal_timeout
        self.planners = {}
        self.stats = PoolStats()
        node.create_subscription(PlannerAnnounce, "/planner_pool/announce", self._on_announce, ANNOUNCE_QOS)

    def _on_announce(self, msg):
        planner = self.planners.get(msg.name)
        if msg.state == PlannerAnnounce.STATE_SHUTDOWN:
            if planner:
                planner.alive = False
            return
        if planner is None or not planner.alive:
            client = ActionClient(self.node, PlanTriplet, msg.action_name)
            self.planners[msg.name] = Planner(msg.name, msg.action_name, client, terrain_hash=msg.terrain_hash)
            self.node.get_logger().info(f"pool: found {msg.name} ({msg.action_name}) on {msg.host}")

    def wait_for_planners(self, count, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            ready = [p for p in self.planners.values() if p.alive and p.client.server_is_ready()]
            if len(ready) >= count:
                return len(ready)
            self.spin_once(timeout_sec=0.1)
        return len([p for p in self.planners.values() if p.alive and p.client.server_is_ready()])

    def solve(self, jobs, progress=None, deadline_s=None, prefetch=None):
        """Solve every job: a dict key -> PlanTriplet.Goal. Returns key -> Result for the
        jobs that succeeded, and key -> message for those the planners refused as bad.
        Dispatch happens in the future callbacks, so a planner that finishes gets its next
        job at once, without waiting for a polling round. `prefetch()` may return a
        speculative (key, goal) for a planner that would otherwise idle while the last
        jobs finish (thesis figure 3.17); its result is returned too."""
        self._jobs = dict(jobs)
        self._requested = set(jobs)
        self._prefetch = prefetch
        self._queue = list(jobs)
        self._results, self._errors = {}, {}
        start = time.monotonic()
        last_report = start
        self._dispatch()
        while self._queue or any(p.job is not None for p in self.planners.values()):
            now = time.monotonic()
            if deadline_s is not None and now - start > deadline_s:
                raise TimeoutError(f"pool: {len(self._queue)} jobs still queued after {deadline_s:.0f} s")
            self._reap(self._queue, now)
            self._dispatch()
            self.spin_once(timeout_sec=0.05)
            if progress and now - last_report > 1.0:
                progress(len(self._results), len(self._queue), sum(p.job is not None for p in self.planners.values()))
                last_report = now
        return self._results, self._errors

    def _dispatch(self):
        for planner in self.planners.values():
            if not (planner.alive and planner.job is None and planner.client.server_is_ready()):
                continue
            if self._queue:
                self._send(planner, self._queue.pop(0))
            elif self._prefetch is not None and any(p.job in self._requested for p in self.planners.values()):
                # only while requested jobs are still being solved: prefetch never delays the result
                extra = self._prefetch()
                if extra is not None:
                    key, goal = extra
                    self._jobs[key] = goal
                    self.stats.prefetched += 1
                    self._send(planner, key)

    def _send(self, planner, key):
        planner.job = key
        planner.sent_at = time.monotonic()
        planner.result = None
        planner.handle = planner.client.send_goal_async(self._jobs[key])
        planner.handle.add_done_callback(lambda future, p=planner, k=key: self._on_goal_response(p, k, future))
        self.stats.dispatched += 1

    def _on_goal_response(self, planner, key, future):
        if planner.job != key:
            return                                  # re-dispatched meanwhile
        goal_handle = future.result()
        if goal_handle is None or not goal_handle.accepted:
            self._requeue(planner, self._queue)
            self._dispatch()
            return
        planner.result = goal_handle.get_result_async()
        planner.result.add_done_callback(lambda f, p=planner, k=key: self._on_result(p, k, f))

    def _on_result(self, planner, key, future):
        if planner.job != key:
            return
        response = future.result()
        result = response.result if response else None
        planner.job = None
        planner.handle = None
        if result is not None and result.success:
            self._results[key] = result
            planner.done += 1
            self.stats.solved += 1
            self.stats.per_planner[planner.name] = planner.done
        elif result is not None and result.message and result.message != "planner busy":
            self._errors[key] = result.message     # the goal itself is bad: re-sending cannot help
            self.stats.failed += 1
        else:
            self._queue.insert(0, key)
            self.stats.redispatched += 1
        self._dispatch()

    def _reap(self, queue, now):
        """Re-queue jobs of planners that died, left the graph, or timed out."""
        for planner in self.planners.values():
            if planner.job is None:
                continue
            gone = not planner.alive or not planner.client.server_is_ready()
            late = now - planner.sent_at > self.goal_timeout
            if gone or late:
                self.node.get_logger().warn(f"pool: {planner.name} {'left' if gone else 'timed out'}; "
                                            f"re-dispatching job {planner.job}")
                if late and not gone and planner.result is not None:
                    planner.alive = False      # a hung planner gets no more work
                self._requeue(planner, queue)

    def _requeue(self, planner, queue):
        queue.insert(0, planner.job)
        planner.job = None
        planner.handle = None
        self.stats.redispatched += 1
