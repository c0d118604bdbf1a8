"""The pool's dispatch policy without DDS: one goal per planner, the next job to whoever is
free first, re-dispatch on rejection, busy, loss, departure and time-out, prefetch only while
requested jobs run, every job answered once."""
from router.dispatch import Dispatcher, Outcome, Slot, guided_batches


def pool(*names):
    return {n: Slot(n) for n in names}


def up(name):
    return True


def test_one_goal_per_planner_and_the_next_job_to_whoever_finishes_first():
    slots = pool("a", "b")
    d = Dispatcher(["j1", "j2", "j3"], slots, goal_timeout=10.0)
    assert d.assignments(up, 0.0) == [("a", "j1"), ("b", "j2")]
    assert d.assignments(up, 0.1) == []                     # nobody is free
    d.accepted("b", "j2")
    d.finished("b", "j2", Outcome.SOLVED, "r2")
    assert d.assignments(up, 0.2) == [("b", "j3")]
    d.finished("a", "j1", Outcome.SOLVED, "r1")
    d.finished("b", "j3", Outcome.SOLVED, "r3")
    assert d.done and d.results == {"j1": "r1", "j2": "r2", "j3": "r3"}
    assert d.stats.per_planner == {"b": 2, "a": 1} and d.stats.dispatched == 3


def test_rejected_busy_and_lost_goals_go_back_to_the_front_bad_goals_do_not():
    slots = pool("a")
    d = Dispatcher(["j1", "j2"], slots, goal_timeout=10.0)
    assert d.assignments(up, 0.0) == [("a", "j1")]
    d.rejected("a", "j1")
    assert d.assignments(up, 0.1) == [("a", "j1")]          # first again
    d.finished("a", "j1", Outcome.BUSY)
    assert d.assignments(up, 0.2) == [("a", "j1")]
    d.finished("a", "j1", Outcome.LOST)
    assert d.assignments(up, 0.3) == [("a", "j1")]
    d.finished("a", "j1", Outcome.BAD_GOAL, "start off the map")
    assert d.assignments(up, 0.4) == [("a", "j2")]
    d.finished("a", "j2", Outcome.SOLVED, "r2")
    assert d.done and d.errors == {"j1": "start off the map"} and d.results == {"j2": "r2"}
    assert d.stats.redispatched == 3 and d.stats.failed == 1


def test_a_planner_that_leaves_or_hangs_loses_its_job_to_the_others():
    slots = pool("a", "b")
    d = Dispatcher(["j1", "j2", "j3"], slots, goal_timeout=5.0)
    d.assignments(up, 0.0)
    d.accepted("a", "j1")
    d.accepted("b", "j2")
    assert d.reap(lambda n: n != "b", 1.0) == [("b", "j2", "left")]
    assert d.assignments(lambda n: n != "b", 1.0) == []     # a still busy, b not ready
    d.finished("a", "j1", Outcome.SOLVED, "r1")
    assert d.assignments(lambda n: n != "b", 1.1) == [("a", "j2")]
    d.accepted("a", "j2")
    assert d.reap(up, 7.0) == [("a", "j2", "timed out")]    # accepted, then silent: hung
    assert not slots["a"].alive
    d.finished("a", "j2", Outcome.SOLVED, "late")           # a late answer is ignored
    assert "j2" not in d.results
    assert d.assignments(up, 7.1) == [("b", "j2")]
    d.finished("b", "j2", Outcome.SOLVED, "r2")
    assert d.assignments(up, 7.2) == [("b", "j3")]
    d.finished("b", "j3", Outcome.SOLVED, "r3")
    assert d.done and sorted(d.results) == ["j1", "j2", "j3"]


def test_prefetch_only_while_requested_jobs_are_in_flight():
    slots = pool("a", "b")
    offered = iter(["p1", "p2", None])
    d = Dispatcher(["j1"], slots, goal_timeout=10.0, prefetch=lambda: next(offered))
    assert d.assignments(up, 0.0) == [("a", "j1"), ("b", "p1")]
    d.finished("b", "p1", Outcome.SOLVED, "rp1")
    assert d.assignments(up, 0.1) == [("b", "p2")]
    d.finished("a", "j1", Outcome.SOLVED, "r1")
    assert d.assignments(up, 0.2) == []                     # j1 done: no more prefetch
    d.finished("b", "p2", Outcome.SOLVED, "rp2")
    assert d.done and d.extra == ["p1", "p2"] and d.stats.prefetched == 2
    assert set(d.results) == {"j1", "p1", "p2"}


def test_feedback_restarts_the_time_out_so_a_long_batch_that_progresses_is_not_reaped():
    slots = pool("a")
    d = Dispatcher(["batch"], slots, goal_timeout=5.0)
    d.assignments(up, 0.0)
    d.accepted("a", "batch")
    d.progressed("a", "batch", 4.0)
    d.progressed("a", "other", 8.0)                         # not its job: ignored
    assert d.reap(up, 8.0) == []
    assert d.reap(up, 9.5) == [("a", "batch", "timed out")]


def test_guided_batches_cover_every_key_once_and_shrink_towards_the_end():
    keys = list(range(64))
    batches = guided_batches(keys, planners=2, max_batch=8)
    assert [k for b in batches for k in b] == keys
    sizes = [len(b) for b in batches]
    assert sizes[0] == 8 and sizes[-1] == 1 and sizes == sorted(sizes, reverse=True)
    assert guided_batches(keys, planners=2, max_batch=1) == [(k,) for k in keys]
    assert guided_batches([], planners=3, max_batch=8) == []
