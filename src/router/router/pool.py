"""Client side of the planner pool: discovery, dispatch, time-outs and re-dispatch.

Planners announce themselves on /planner_pool/announce (transient local). The pool sends
jobs in PlanTriplets batches (dispatch.guided_batches: large first, single last, so the
action round trip is paid once per batch), keeps one goal in flight per planner and hands
the next batch to whichever planner finishes first (thesis figure 3.18). A batch that is
rejected, aborted for being busy, sends no feedback for the goal time-out, or whose
planner announces shutdown or vanishes from the graph goes back to the queue whole, so no
job is lost while at least one planner lives."""
import itertools
import time
from dataclasses import dataclass

import rclpy
from rclpy.action import ActionClient

from swarm_contracts import names, timeouts
from swarm_contracts.parameters import setting
from swarm_contracts.qos import ANNOUNCE_QOS
from swarm_msgs.action import PlanTriplets
from swarm_msgs.msg import PlannerAnnounce, TripletJob

from .dispatch import Dispatcher, Outcome, Slot, Stats, guided_batches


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


OUTCOME_OF_CODE = {PlanTriplets.Result.CODE_SOLVED: Outcome.SOLVED,
                   PlanTriplets.Result.CODE_BUSY: Outcome.BUSY,
                   PlanTriplets.Result.CODE_BAD_GOAL: Outcome.BAD_GOAL,
                   PlanTriplets.Result.CODE_CANCELED: Outcome.LOST}

# what a batch's goals share (the weights and settings); the rest is per job
SHARED_FIELDS = ("alpha", "beta", "delta", "lambda_kill", "omega", "turn_limit", "population",
                 "generations", "selection_rule", "omit_pareto", "revealed_threats", "avoid_margin_m")


def shared_of(goal) -> tuple:
    """A goal's SHARED_FIELDS, hashable (a sequence field as a tuple): goals with the same go in one batch."""
    values = (getattr(goal, f) for f in SHARED_FIELDS)
    return tuple(tuple(v) if not isinstance(v, (str, bytes)) and hasattr(v, "__len__") else v for v in values)


def outcome_of(result, jobs) -> Outcome:
    if result is None:
        return Outcome.LOST
    if result.success:     # a short answer would lose jobs: send the batch again
        return Outcome.SOLVED if len(result.solutions) == jobs else Outcome.LOST
    return OUTCOME_OF_CODE.get(result.code, Outcome.LOST)


def batch_goal(goals):
    """One PlanTriplets goal for PlanTriplet goals that share SHARED_FIELDS."""
    batch = PlanTriplets.Goal(jobs=[TripletJob(start=g.start, mid=g.mid, end=g.end, seed=g.seed, job_id=g.job_id)
                                    for g in goals])
    for name in SHARED_FIELDS:
        setattr(batch, name, getattr(goals[0], name))
    return batch


@dataclass(frozen=True)
class PoolSettings:
    """How the router uses its planner pool: the one home of these defaults (the router
    node's parameters are derived from them)."""
    min_planners: int = setting(1, "planners to wait for before starting")
    planner_wait: float = setting(300.0, "seconds to wait for them")
    goal_timeout: float = setting(timeouts.GOAL_S, "seconds without progress (a triplet of the goal solved) before "
                                                   "its goal is re-dispatched to another planner")
    max_batch: int = setting(8, "triplets per planner goal at most (PlanTriplets batches; 1: one a goal)")

    def problems(self) -> list:
        checks = (("min_planners", self.min_planners >= 1, "must be >= 1"),
                  ("planner_wait", self.planner_wait > 0, "must be > 0 s"),
                  ("goal_timeout", self.goal_timeout > 0, "must be > 0 s"),
                  ("max_batch", self.max_batch >= 1, "must be >= 1 triplet per goal"))
        return [(name, what) for name, ok, what in checks if not ok]


class PlannerPool:
    def __init__(self, node, goal_timeout=PoolSettings.goal_timeout, executor=None, max_batch=PoolSettings.max_batch):
        self.node = node
        self.max_batch = max_batch      # triplets per goal at most (1: one a goal)
        self._batch_ids = itertools.count()
        # the pool processes about one feedback message per planner generation: a fast
        # executor matters (rclpy's EventsExecutor dispatches far cheaper than spin_once)
        self.spin_once = executor.spin_once if executor is not None else (
            lambda timeout_sec: rclpy.spin_once(node, timeout_sec=timeout_sec))
        self.goal_timeout = goal_timeout
        self.planners = {}
        self.slots = {}                 # name -> dispatch.Slot, the policy's view
        self.stats = Stats()
        self.identity = None            # once set, planners announcing another one are not used
        node.create_subscription(PlannerAnnounce, names.ANNOUNCE, self._on_announce, ANNOUNCE_QOS)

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
            if not msg.batch_action_name:
                self.node.get_logger().error(f"pool: not using {msg.name}: it announces no PlanTriplets action")
                return
            client = ActionClient(self.node, PlanTriplets, msg.batch_action_name)
            self.planners[msg.name] = Planner(msg.name, msg.batch_action_name, client, terrain_hash=msg.terrain_hash,
                                              settings_hash=msg.settings_hash, turn_limit=msg.turn_limit,
                                              min_leg_m=msg.min_leg_m)
            self.slots[msg.name] = Slot(msg.name)
            self.node.get_logger().info(f"pool: found {msg.name} ({msg.batch_action_name}) on {msg.host}")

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
        """Solve every job: a dict key -> PlanTriplet.Goal. Returns key -> TripletSolution for
        the jobs that succeeded, and key -> message for those the planners refused as bad.
        Dispatch happens in the future callbacks, so a planner that finishes gets its next
        batch at once, without waiting for a polling round. `prefetch()` may return a
        speculative (key, goal) for a planner that would otherwise idle while the last
        jobs finish (thesis figure 3.17); its result is returned too."""
        self._batches = {}              # batch id -> [(key, goal)]
        groups = {}
        for key, goal in jobs.items():
            groups.setdefault(shared_of(goal), []).append((key, goal))
        planners = max(1, len([s for s in self.slots.values() if s.alive]))
        batch_ids = []
        for members in groups.values():
            for batch in guided_batches(members, planners, self.max_batch):
                batch_ids.append(self._new_batch(list(batch)))

        def next_prefetch():
            extra = prefetch() if prefetch is not None else None
            return None if extra is None else self._new_batch([extra])
        self._policy = Dispatcher(batch_ids, self.slots, self.goal_timeout,
                                  next_prefetch if prefetch else None, self.stats)
        start = time.monotonic()
        last_report = start
        self._dispatch()
        while not self._policy.done:
            now = time.monotonic()
            if deadline_s is not None and now - start > deadline_s:
                raise TimeoutError(f"pool: {self._count(self._policy.queue)} jobs still queued after {deadline_s:.0f} s")
            for name, batch_id, why in self._policy.reap(self._ready, now):
                self.node.get_logger().warn(f"pool: {name} {why}; re-dispatching jobs "
                                            f"{[key for key, _ in self._batches[batch_id]]}")
            self._dispatch()
            self.spin_once(timeout_sec=0.05)
            if progress and now - last_report > 1.0:
                done = self._count(self._policy.results) + self._count(self._policy.errors)
                progress(done, self._count(self._policy.queue),
                         self._count([s.job for s in self.slots.values() if s.job is not None]))
                last_report = now
        return self._split()

    def _new_batch(self, members):
        batch_id = next(self._batch_ids)
        self._batches[batch_id] = members
        return batch_id

    def _count(self, batch_ids):
        return sum(len(self._batches[b]) for b in batch_ids if b in self._batches)

    def _split(self):
        """Per-job results and errors from the dispatcher's per-batch ones."""
        results, errors = {}, {}
        for batch_id, result in self._policy.results.items():
            for (key, _), solution in zip(self._batches[batch_id], result.solutions):
                if solution.success:
                    results[key] = solution
                else:
                    errors[key] = solution.message or f"code {solution.code}"
        for batch_id, message in self._policy.errors.items():
            for key, _ in self._batches[batch_id]:
                errors[key] = message
        return results, errors

    def _dispatch(self):
        for name, batch_id in self._policy.assignments(self._ready, time.monotonic()):
            goal = batch_goal([goal for _, goal in self._batches[batch_id]])
            sent = self.planners[name].client.send_goal_async(
                goal, feedback_callback=lambda _, n=name, b=batch_id: self._policy.progressed(n, b, time.monotonic()))
            sent.add_done_callback(lambda future, n=name, b=batch_id: self._on_goal_response(n, b, future))

    def _on_goal_response(self, name, batch_id, future):
        if not self._policy.current(name, batch_id):
            return                                  # re-dispatched meanwhile
        goal_handle = future.result()
        if goal_handle is None or not goal_handle.accepted:
            self._policy.rejected(name, batch_id)
            self._dispatch()
            return
        self._policy.accepted(name, batch_id)
        goal_handle.get_result_async().add_done_callback(lambda f, n=name, b=batch_id: self._on_result(n, b, f))

    def _on_result(self, name, batch_id, future):
        if not self._policy.current(name, batch_id):
            return                                  # re-dispatched meanwhile, or an earlier solve's
        response = future.result()
        result = response.result if response else None
        outcome = outcome_of(result, len(self._batches[batch_id]))
        self._policy.finished(name, batch_id, outcome, result.message if outcome is Outcome.BAD_GOAL else result)
        self._dispatch()
