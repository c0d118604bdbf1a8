"""planner node: one member of the planner pool.

Runs as /planner_pool/<planner_name>, serves ~/plan_triplet (one triplet a goal) and
~/plan_triplets (a batch a goal, what the router's pool sends), announces itself (and its
idle/busy state) on /planner_pool/announce (transient local) so routers find the pool at
run time on any host of the DDS domain. Start several with distinct names:
  planner --ros-args --params-file config/planner.yaml -r __node:=planner_1"""
import dataclasses
import math
import socket
import threading
import time

import rclpy
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node

from swarm_contracts import names
from swarm_contracts.qos import ANNOUNCE_QOS
from swarm_contracts.status import READY, StatusWriter, node_or_exit, spin_until_shutdown
from swarm_msgs.action import PlanTriplet, PlanTriplets
from swarm_msgs.msg import PlannerAnnounce, TripletSolution
from terrain_server.client import fetch_terrain, layers_of
from terrain_server.errors import TerrainInputError

from .config import PARAMETERS, planner_config, settings_hash
from .planner import plan_triplet
from .problem import PlannedSurfaces, PlanningError, Surface
from .ros_convert import fill_result, goal_problem, surface_from_response


class PlannerNode(Node):
    def __init__(self):
        # the pool member's name is the node name: remap it with `-r __node:=planner_3`
        super().__init__(names.planner_name(0), namespace=names.POOL_NAMESPACE)
        for key, (default, text) in PARAMETERS.items():
            self.declare_parameter(key, default, ParameterDescriptor(description=text))
        p = {key: self.get_parameter(key).value for key in PARAMETERS}
        self.planner_name = self.get_name()
        self.settings, self.vehicle, self.weights = planner_config(p)
        self.settings_hash = settings_hash(self.settings, self.vehicle)
        self.surface = self._fetch_terrain(p["terrain_service"], p["terrain_timeout"])
        self._warm_up()
        self.busy = threading.Lock()
        self.goals_done = 0
        self.jobs_done = 0
        group = ReentrantCallbackGroup()
        self.announce_pub = self.create_publisher(PlannerAnnounce, names.ANNOUNCE, ANNOUNCE_QOS)
        self.action_name = f"{self.get_fully_qualified_name()}/{names.PLAN_TRIPLET}"
        self.batch_action_name = f"{self.get_fully_qualified_name()}/{names.PLAN_TRIPLETS}"
        self.server = ActionServer(self, PlanTriplet, "~/" + names.PLAN_TRIPLET, execute_callback=self.execute,
                                   goal_callback=self.on_goal, cancel_callback=self.on_cancel,
                                   callback_group=group)
        self.batch_server = ActionServer(self, PlanTriplets, "~/" + names.PLAN_TRIPLETS, execute_callback=self.execute_batch,
                                         goal_callback=self.on_goal, cancel_callback=self.on_cancel,
                                         callback_group=group)
        self.announce(PlannerAnnounce.STATE_IDLE)
        self.get_logger().info(f"ready: {self.action_name} (vehicle {self.vehicle.speed:g} m/s, turn radius "
                               f"{self.vehicle.turn_radius:.0f} m, turn limit {math.degrees(self.vehicle.turn_limit):.0f} "
                               f"deg, min leg {self.vehicle.min_leg:.0f} m)")
        StatusWriter(self).send(READY, action=self.action_name, batch_action=self.batch_action_name,
                                terrain_hash=self.surface.content_hash, settings_hash=self.settings_hash,
                                turn_radius_m=self.vehicle.turn_radius, min_leg_m=self.vehicle.min_leg)

    def _fetch_terrain(self, service, timeout):
        try:
            response = fetch_terrain(self, service, timeout)
            surface = surface_from_response(response)
            # every threat's mask: the layers of a pop-up threat a goal says is revealed
            self.planned = PlannedSurfaces(layers_of(response))
        except TerrainInputError as exc:
            raise PlanningError(str(exc)) from None
        self.get_logger().info(f"layers {surface.rows} x {surface.cols} at {surface.cell_size:g} m, "
                               f"hash {surface.content_hash[:12]}")
        return surface

    def _warm_up(self):
        """Load (or compile) every numba kernel now, so the first goal is not slow."""
        t0 = time.perf_counter()
        surf = self.surface
        points = [surf.centre_of(int(surf.rows * fr), int(surf.cols * fc))
                  for fr, fc in ((0.25, 0.25), (0.5, 0.5), (0.75, 0.25))]
        tiny = dataclasses.replace(self.settings, population=10, generations=2)
        try:
            plan_triplet(surf, *points, self.weights, self.vehicle, tiny, seed=1)
        except PlanningError as exc:   # a degenerate map: the first goal compiles instead
            self.get_logger().warn(f"warm-up skipped: {exc}")
        self.get_logger().info(f"kernels ready in {time.perf_counter() - t0:.1f} s")

    def surface_for(self, goal) -> Surface:
        """The surface a goal is planned on: the terrain server's (the threats known at
        take-off), or with the hidden threats it names revealed (Layers.planned)."""
        revealed = tuple(sorted({int(k) for k in goal.revealed_threats}))
        if not revealed:
            return self.surface
        threats = self.planned.layers.threats
        wrong = [k for k in revealed if k >= len(threats) or not threats[k].hidden]
        if wrong:
            raise PlanningError(f"revealed_threats: {wrong} name no hidden threat of the terrain server's "
                                f"{len(threats)} (hidden: {[k for k, t in enumerate(threats) if t.hidden]})")
        margin = float(goal.avoid_margin_m)
        if not math.isfinite(margin) or margin < 0:
            raise PlanningError(f"avoid_margin_m: must be >= 0 m, got {goal.avoid_margin_m}")
        derived = len(self.planned.cache)
        surface = self.planned(self.planned.layers.visible_threats() + list(revealed), margin)
        if len(self.planned.cache) > derived:
            self.get_logger().info(f"threats {list(revealed)} revealed: layers derived, hash {surface.content_hash[:12]}")
        return surface

    def announce(self, state):
        msg = PlannerAnnounce(name=self.planner_name, action_name=self.action_name,
                              batch_action_name=self.batch_action_name, state=state,
                              terrain_hash=self.surface.content_hash, settings_hash=self.settings_hash,
                              turn_limit=self.vehicle.turn_limit, min_leg_m=self.vehicle.min_leg,
                              host=socket.gethostname(),
                              goals_done=self.goals_done, jobs_done=self.jobs_done)
        msg.stamp = self.get_clock().now().to_msg()
        self.announce_pub.publish(msg)

    def on_goal(self, goal_request):
        # one goal at a time: a busy planner refuses, and the router sends it elsewhere
        return GoalResponse.REJECT if self.busy.locked() else GoalResponse.ACCEPT

    def on_cancel(self, goal_handle):
        return CancelResponse.ACCEPT

    def _claim(self, goal_handle, result):
        """Take the planner for this goal, or abort the goal as busy (one goal at a time)."""
        if not self.busy.acquire(blocking=False):
            goal_handle.abort()
            result.code = result.CODE_BUSY
            result.message = "planner busy"
            return False
        self.announce(PlannerAnnounce.STATE_BUSY)
        return True

    def execute_batch(self, goal_handle):
        """Every job of a PlanTriplets goal in turn, one feedback message per job; a job that
        cannot be planned gets a BAD_GOAL solution and the others go on."""
        goal = goal_handle.request
        result = PlanTriplets.Result(planner_name=self.planner_name)
        if not self._claim(goal_handle, result):
            return result
        t0 = time.perf_counter()
        try:
            weights, vehicle, settings = goal_problem(goal, self.weights, self.vehicle, self.settings)
            surface = self.surface_for(goal)
            feedback = PlanTriplets.Feedback(jobs_total=len(goal.jobs))
            for job in goal.jobs:
                solution = TripletSolution(job_id=job.job_id)
                points = [(p.x, p.y) for p in (job.start, job.mid, job.end)]
                try:
                    triplet = plan_triplet(surface, *points, weights, vehicle, settings, job.seed,
                                           None, lambda: goal_handle.is_cancel_requested)
                    fill_result(solution, surface, triplet, None, with_pareto=not goal.omit_pareto)
                    self._log_solved(job.job_id, solution, triplet)
                except PlanningError as exc:
                    if goal_handle.is_cancel_requested:
                        break
                    solution.success = False
                    solution.code = TripletSolution.CODE_BAD_GOAL
                    solution.message = str(exc)
                    self.get_logger().warn(f"job {job.job_id or '-'} cannot be planned: {exc}")
                if goal_handle.is_cancel_requested:
                    break
                result.solutions.append(solution)
                feedback.jobs_done = len(result.solutions)
                feedback.last_job_id = job.job_id
                goal_handle.publish_feedback(feedback)
            if goal_handle.is_cancel_requested:
                goal_handle.canceled()
                result.code = PlanTriplets.Result.CODE_CANCELED
                result.message = f"cancelled after {len(result.solutions)} of {len(goal.jobs)} jobs"
                return result
            result.success = True
            goal_handle.succeed()
            self.goals_done += 1
            solved = sum(s.success for s in result.solutions)
            self.get_logger().info(f"batch: {solved} of {len(goal.jobs)} triplets solved in "
                                   f"{(time.perf_counter() - t0) * 1e3:.0f} ms")
        except PlanningError as exc:            # the shared weights or settings
            result.success = False
            result.code = PlanTriplets.Result.CODE_BAD_GOAL
            result.message = str(exc)
            goal_handle.abort()
            self.get_logger().warn(f"batch of {len(goal.jobs)} aborted: {exc}")
        finally:
            self.busy.release()
            self.announce(PlannerAnnounce.STATE_IDLE)
        return result

    def _log_solved(self, job_id, answer, triplet):
        """Log a solved job and announce the count (the launcher's chaos waits on it)."""
        if triplet.infeasible_dropped:
            self.get_logger().error(f"job {job_id or '-'}: {triplet.infeasible_dropped} archived paths "
                                    "broke the turn or leg rules and were left out (a planner bug)")
        self.get_logger().info(f"job {job_id or '-'}: {len(answer.waypoints)} waypoints, cost "
                               f"{triplet.cost:.0f} risk {triplet.risk:.0f} in {triplet.solve_time_s * 1e3:.0f} ms")
        self.jobs_done += 1
        self.announce(PlannerAnnounce.STATE_BUSY)

    def execute(self, goal_handle):
        goal = goal_handle.request
        result = PlanTriplet.Result(job_id=goal.job_id, planner_name=self.planner_name)
        if not self._claim(goal_handle, result):
            return result
        try:
            weights, vehicle, settings = goal_problem(goal, self.weights, self.vehicle, self.settings)
            surface = self.surface_for(goal)
            points = [(p.x, p.y) for p in (goal.start, goal.mid, goal.end)]
            feedback = PlanTriplet.Feedback()

            period = max(1, goal.feedback_period)

            def report(generation, best_cost, best_risk, archive_size):
                if generation % period and generation != settings.generations:
                    return
                feedback.generation = generation
                feedback.best_cost = best_cost
                feedback.best_risk = best_risk
                feedback.archive_size = archive_size
                goal_handle.publish_feedback(feedback)

            triplet = plan_triplet(surface, *points, weights, vehicle, settings, goal.seed, report,
                                   lambda: goal_handle.is_cancel_requested)
            fill_result(result, surface, triplet, self.planner_name, with_pareto=not goal.omit_pareto)
            goal_handle.succeed()
            self.goals_done += 1
            self._log_solved(goal.job_id, result, triplet)
        except PlanningError as exc:
            result.success = False
            result.message = str(exc)
            if goal_handle.is_cancel_requested:
                result.code = PlanTriplet.Result.CODE_CANCELED
                goal_handle.canceled()
            else:
                result.code = PlanTriplet.Result.CODE_BAD_GOAL
                goal_handle.abort()
                self.get_logger().warn(f"job {goal.job_id or '-'} aborted: {exc}")
        finally:
            self.busy.release()
            self.announce(PlannerAnnounce.STATE_IDLE)
        return result


def main(args=None):
    node = node_or_exit(names.PLANNER, PlannerNode, (PlanningError,), args)
    executor = MultiThreadedExecutor(num_threads=3)
    executor.add_node(node)

    def leave():
        if rclpy.ok():   # after an external shutdown the context is gone
            node.announce(PlannerAnnounce.STATE_SHUTDOWN)
        executor.shutdown()
    spin_until_shutdown(node, executor.spin, leave)


if __name__ == "__main__":
    main()
