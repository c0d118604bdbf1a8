"""The mission's outcome rule (outcome.Accounting) where the answer is known."""
import math

from swarm_bringup.outcome import MODE_FINISHED, Accounting, result_line

ROUTES = [(0, [(0, 1000.0, 0.0), (1, 2000.0, 0.0)]), (1, [(2, 0.0, 1000.0)])]


def test_a_target_is_reached_only_by_its_own_subswarm_within_the_radius():
    acc = Accounting(ROUTES, radius_m=150.0)
    for tick in range(0, 25):
        acc.observe(0, 0, tick, 0, tick * 100.0, 20.0, 0)           # sub-swarm 0 flies along x
        acc.observe(1, 0, tick, 0, tick * 100.0 - 300.0, -20.0, 0)  # 3 ticks behind
        acc.observe(2, 1, tick, 0, tick * 100.0, 1000.0, 0)         # sub-swarm 1 flies along y = 1000
    acc.observe(0, 0, 25, 0, 0.0, 0.0, MODE_FINISHED)
    result = acc.result(step_s=0.5)
    t0, t1, t2 = result["targets"]
    assert t0["reached"] and t0["uavs"] == 2 and t0["subswarm_id"] == 0
    assert t0["first_s"] == 9 * 0.5 and t0["last_s"] == 12 * 0.5     # 1000 - 150 m first at tick 9
    assert t1["reached"] and math.isclose(t1["closest_m"], 20.0)
    # sub-swarm 1 passed 1000 m from target 2 (0, 1000) at tick 0 only at x = 0: that is within
    assert t2["reached"] and t2["uavs"] == 1 and t2["first_s"] == 0.0
    assert result["uavs_total"] == 3 and result["uavs_home"] == 1 and result["all_targets_reached"]


def test_a_rolled_back_pass_does_not_count_and_losses_are_counted():
    acc = Accounting([(0, [(0, 1000.0, 0.0)])], radius_m=150.0)
    acc.observe(0, 0, 10, 0, 1000.0, 0.0, 0)      # optimistic state: over the target
    acc.observe(0, 0, 10, 1, 1000.0, 400.0, 0)    # the same tick after a rollback: 400 m off
    acc.observe(0, 0, 11, 1, 1100.0, 400.0, 0)
    acc.declare_lost(0)
    result = acc.result(step_s=1.0)
    assert not result["targets"][0]["reached"] and math.isnan(result["targets"][0]["first_s"])
    assert result["targets"][0]["closest_m"] == 400.0          # not the rolled-back 0 m
    assert result["uavs_lost"] == 1 and result["uavs_home"] == 0 and not result["all_targets_reached"]
    assert result["lost_uav_ids"] == [0]
    assert result_line(result) == "INCOMPLETE: 0/1 targets reached (not reached: [0]), 0/1 UAVs home, 1 lost (UAVs 0)"


def test_lost_uavs_are_named_as_runs_in_the_result_line():
    acc = Accounting([(0, [(0, 1000.0, 0.0)])], radius_m=150.0)
    for uav in (12, 10, 11, 15):
        acc.observe(uav, 0, 0, 0, 0.0, 0.0, 0)
        acc.declare_lost(uav)
    assert result_line(acc.result(step_s=1.0)).endswith("4 lost (UAVs 10-12, 15)")


def test_a_revision_moves_a_target_and_the_result_names_what_was_dropped():
    """Target 1 moves from sub-swarm 0 to sub-swarm 1 at tick 100: a pass by sub-swarm 1
    before that tick does not count, one after does; target 2 is dropped for capacity."""
    from swarm_bringup.outcome import Accounting, result_line
    acc = Accounting([(0, [(0, 0.0, 0.0), (1, 1000.0, 0.0)]), (1, [(2, 5000.0, 0.0)])], radius_m=150.0)
    acc.observe(7, 1, 50, 0, 1000.0, 0.0, 0)          # sub-swarm 1 over target 1 before it serves it
    acc.revise(100, [(0, [(0, 0.0, 0.0)]), (1, [(1, 1000.0, 0.0)])], {2: "capacity"})
    acc.observe(3, 0, 120, 0, 0.0, 10.0, 0)
    outcome = {t.target_id: t for t in acc.targets(0.5)}
    assert outcome[0].reached and not outcome[1].reached and outcome[2].dropped == "capacity"
    acc.observe(7, 1, 140, 0, 1000.0, 20.0, 0)
    result = acc.result(0.5)
    assert [t["reached"] for t in result["targets"]] == [True, True, False]
    assert result["targets"][1]["subswarm_id"] == 1 and result["targets"][1]["first_s"] == 70.0
    assert "2/3 targets reached; dropped for capacity: [2]" in result_line(result)


def test_the_outcomes_constants_are_the_messages():
    """outcome.py is ROS-free, so it copies message constants: they must stay equal."""
    from swarm_bringup import outcome
    from swarm_msgs.msg import UavLost, UavState, Waypoint
    assert outcome.MODE_FINISHED == UavState.MODE_FINISHED
    assert outcome.NO_SUBSWARM == Waypoint.TARGET_NONE == 2 ** 32 - 1
    assert [outcome.LOSS_CAUSES.index(c) for c in ("host", "threat", "event", "timeout")] == [
        UavLost.CAUSE_HOST, UavLost.CAUSE_THREAT, UavLost.CAUSE_EVENT, UavLost.CAUSE_TIMEOUT]


def test_losses_are_counted_by_cause_and_named_in_the_result_line():
    acc = Accounting([(0, [(0, 1000.0, 0.0)])], radius_m=150.0)
    for uav, cause in ((0, 1), (1, 1), (2, 2), (1, 0)):       # UAV 1 twice: its first cause counts
        acc.observe(uav, 0, 10, 0, 0.0, 0.0, 0)
        acc.declare_lost(uav, cause)
    result = acc.result(0.5)
    assert (result["uavs_lost"], result["uavs_lost_host"], result["uavs_lost_threat"], result["uavs_lost_event"]) == (
        3, 0, 2, 1)
    assert "3 lost (UAVs 0-2; threat 2, event 1)" in result_line(result)
    only_host = Accounting([(0, [(0, 1000.0, 0.0)])], radius_m=150.0)
    only_host.observe(0, 0, 10, 0, 0.0, 0.0, 0)
    only_host.declare_lost(0)
    assert result_line(only_host.result(0.5)).endswith("1 lost (UAVs 0)")
    stuck = Accounting([(0, [(0, 1000.0, 0.0)])], radius_m=150.0)      # alive, waiting: not its host
    stuck.observe(28, 0, 10, 0, 0.0, 0.0, 0)
    stuck.declare_lost(28, 3)
    assert stuck.result(0.5)["uavs_lost_timeout"] == 1 and stuck.result(0.5)["uavs_lost_host"] == 0
    assert result_line(stuck.result(0.5)).endswith("1 lost (UAVs 28; timeout 1)")
