"""The report's reading of a bag without ROS: which recorded states a rollback voided."""
from swarm_bringup.report import _voided_after


def test_a_rollback_voids_the_earlier_epochs_states_after_its_tick():
    # epoch 0 rolled back to tick 100 (epoch 1 begins), epoch 1 to tick 90 (epoch 2), epoch 2 never
    voided = _voided_after([(100, 1), (90, 2)])
    assert voided == {0: 90, 1: 90}
    assert 2 not in voided                     # the latest epoch stands
    assert _voided_after([]) == {}
