"""The planner pool's message side without DDS: which goals share a batch, the batch goal
they become, and how a planner's answer becomes the dispatch policy's outcome (the policy
itself is tested in test_dispatch.py, the pool over DDS in test_router_node.py)."""
from path_planner.problem import Weights
from router.dispatch import Outcome
from router.goals import triplet_goal
from router.pool import SHARED_FIELDS, batch_goal, outcome_of, shared_of
from swarm_msgs.action import PlanTriplets
from swarm_msgs.msg import TripletSolution

WEIGHTS = Weights()


def test_goals_share_a_batch_only_with_the_same_weights_settings_and_known_threats():
    a = triplet_goal((0, 0), (1000, 0), (0, 1000), WEIGHTS, 1, "a")
    b = triplet_goal((5, 0), (1000, 5), (0, 900), WEIGHTS, 2, "b")
    popup = triplet_goal((0, 0), (1000, 0), (0, 1000), WEIGHTS, 1, "c", revealed_threats=[3], avoid_margin_m=800.0)
    other = triplet_goal((0, 0), (1000, 0), (0, 1000), Weights(alpha=2.0), 1, "d")
    assert shared_of(a) == shared_of(b)
    assert len({shared_of(g) for g in (a, popup, other)}) == 3
    hash(shared_of(popup))                       # a sequence field is made hashable (a dict key)


def test_a_batch_goal_carries_every_shared_field_and_each_job_its_own():
    goals = [triplet_goal((0, 0), (1000, 0), (0, 1000 + k), WEIGHTS, k, f"j{k}", revealed_threats=[2, 5],
                          avoid_margin_m=750.0) for k in range(3)]
    batch = batch_goal(goals)
    for name in SHARED_FIELDS:
        value = getattr(batch, name)
        assert (list(value) if name == "revealed_threats" else value) == (
            list(getattr(goals[0], name)) if name == "revealed_threats" else getattr(goals[0], name)), name
    assert [(j.job_id, j.seed, j.end.y) for j in batch.jobs] == [("j0", 0, 1000.0), ("j1", 1, 1001.0),
                                                                ("j2", 2, 1002.0)]


def test_a_planners_answer_becomes_the_policys_outcome():
    def result(success, code=0, solutions=0):
        return PlanTriplets.Result(success=success, code=code, solutions=[TripletSolution()] * solutions)
    assert outcome_of(None, 2) is Outcome.LOST                                    # no answer at all
    assert outcome_of(result(True, solutions=2), 2) is Outcome.SOLVED
    assert outcome_of(result(True, solutions=1), 2) is Outcome.LOST               # a short answer: send again
    assert outcome_of(result(False, PlanTriplets.Result.CODE_BUSY), 2) is Outcome.BUSY
    assert outcome_of(result(False, PlanTriplets.Result.CODE_BAD_GOAL), 2) is Outcome.BAD_GOAL
    assert outcome_of(result(False, PlanTriplets.Result.CODE_CANCELED), 2) is Outcome.LOST
    assert outcome_of(result(False, 99), 2) is Outcome.LOST
