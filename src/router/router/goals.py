"""The PlanTriplet goal of a triplet, for the take-off router and the in-flight one alike:
its three points, the mission's weights (every one of the five sent, so that a planner never
substitutes its own defaults for a weight the mission left out) and the goal seed."""
from geometry_msgs.msg import Point

from swarm_msgs.action import PlanTriplet


def triplet_goal(a, b, c, weights, seed, job_id, revealed_threats=(), avoid_margin_m=0.0) -> PlanTriplet.Goal:
    """a, b, c: (x, y) map metres; weights: path_planner.problem.Weights; revealed_threats:
    the hidden threats (terrain server indices) the plan knows, avoided by avoid_margin_m."""
    return PlanTriplet.Goal(
        start=Point(x=float(a[0]), y=float(a[1])), mid=Point(x=float(b[0]), y=float(b[1])),
        end=Point(x=float(c[0]), y=float(c[1])),
        alpha=weights.alpha, beta=weights.beta, delta=weights.delta, lambda_kill=weights.lambda_kill,
        omega=weights.omega, seed=int(seed), job_id=str(job_id), feedback_period=10, omit_pareto=True,
        revealed_threats=[int(k) for k in revealed_threats], avoid_margin_m=float(avoid_margin_m))
