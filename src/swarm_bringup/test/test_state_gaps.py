"""StateGaps: which states a recording lacks, on streams where the answer is known."""
from swarm_bringup.state_gaps import ANY_EPOCH, StateGaps


def feed(gaps, uav, ticks, epoch):
    for t in ticks:
        gaps.observe(uav, t, epoch)


def test_a_complete_stream_with_rollbacks_lacks_nothing():
    gaps = StateGaps()
    gaps.tick(0, 0)
    feed(gaps, 3, range(0, 61), 0)
    gaps.tick(35, 1)                                  # rollback: the state at 35 is kept
    feed(gaps, 3, range(36, 80), 1)
    gaps.tick(120, 2)                                 # a UAV lost: a new epoch, no rollback
    feed(gaps, 3, range(80, 121), 1)
    feed(gaps, 3, range(121, 130), 2)
    assert gaps.missing() == 0 and gaps.found == 0


def test_a_hole_inside_an_epoch_is_wanted_until_it_is_fetched_again():
    gaps = StateGaps()
    gaps.tick(0, 0)
    feed(gaps, 6, list(range(0, 11)) + list(range(19, 30)), 0)      # 11..18 never arrived
    assert gaps.wanted[6] == {t: 0 for t in range(11, 19)} and gaps.uavs_missing() == [6]
    assert not gaps.fill(6, 12, 1)                    # another epoch's 12 is not the one wanted
    assert not gaps.fill(6, 25, 0)                    # recorded already
    for t in range(0, 30):                            # the writer's history, replayed
        gaps.fill(6, t, 0)
    assert gaps.missing() == 0 and gaps.found == gaps.filled == 8


def test_holes_across_a_rollback_are_the_old_epochs_up_to_its_start_and_the_new_ones_after():
    gaps = StateGaps()
    gaps.tick(0, 0)
    feed(gaps, 1, range(0, 31), 0)                    # lost: 31..35 of epoch 0 ...
    gaps.tick(35, 1)
    feed(gaps, 1, range(38, 50), 1)                   # ... and 36, 37 of epoch 1
    assert gaps.wanted[1] == {31: 0, 32: 0, 33: 0, 34: 0, 35: 0, 36: 1, 37: 1}


def test_the_new_epochs_lost_head_counts_even_when_the_old_epoch_ran_past_it():
    gaps = StateGaps()
    gaps.tick(0, 0)
    feed(gaps, 2, range(0, 61), 0)
    gaps.tick(35, 1)
    feed(gaps, 2, range(40, 45), 1)                   # 36..39 of epoch 1 lost
    assert gaps.wanted[2] == {36: 1, 37: 1, 38: 1, 39: 1}


def test_an_epoch_whose_first_tick_comes_after_its_states_is_checked_when_it_comes():
    gaps = StateGaps()
    gaps.tick(0, 0)
    feed(gaps, 4, range(0, 21), 0)
    feed(gaps, 4, range(24, 30), 1)                   # epoch 1's tick not heard yet
    assert gaps.missing() == 0
    gaps.tick(20, 1)
    assert gaps.wanted[4] == {21: 1, 22: 1, 23: 1}


def test_a_late_first_state_wants_everything_before_it_from_any_epoch():
    gaps = StateGaps()
    gaps.observe(5, 3, 0)
    assert gaps.wanted[5] == {0: ANY_EPOCH, 1: ANY_EPOCH, 2: ANY_EPOCH}
    assert gaps.fill(5, 1, 4) and gaps.missing(5) == 2


def test_a_stream_that_stops_short_of_its_last_state_is_unfinished_at_the_end():
    gaps = StateGaps()
    gaps.tick(0, 0)
    feed(gaps, 1, range(0, 40), 0)
    gaps.observe(1, 40, 0, last=True)                 # home: nothing follows
    feed(gaps, 2, range(0, 100), 0)                   # flying to the end (the clock's end is tick 100)
    feed(gaps, 3, range(0, 70), 0)                    # its tail, 70 on, still on its way
    feed(gaps, 4, range(0, 50), 0)                    # declared lost
    assert gaps.unfinished(100, lost={4}) == [3] and gaps.missing() == 0
    gaps.observe(3, 70, 0)
    assert gaps.unfinished(100, lost={4}) == [3]
    gaps.observe(3, 71, 0, last=True)
    assert gaps.unfinished(100, lost={4}) == []


def test_a_rollback_after_a_uav_came_home_makes_it_fly_again():
    gaps = StateGaps()
    gaps.tick(0, 0)
    feed(gaps, 1, range(0, 30), 0)
    gaps.observe(1, 30, 0, last=True)
    gaps.tick(20, 1)                                  # rolled back to 20: it flies 21 on again
    feed(gaps, 1, range(21, 25), 1)
    assert gaps.unfinished(100) == [1]
    gaps.observe(1, 31, 1, last=True)
    assert gaps.unfinished(100) == []
