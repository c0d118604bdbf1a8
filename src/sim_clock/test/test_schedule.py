"""The synchronisation schedule: periodic syncs, requested syncs, turn-sync, warp windows."""
from sim_clock.schedule import FLAG_FINISHED, FLAG_SYNC_REQUESTED, FLAG_WAYPOINT_REACHED, SYNC, TURN_SYNC, WARP, Ack, Schedule


def lockstep(**kw):
    s = Schedule(sync_period_steps=10, sync_duration_steps=3, end_tick=100, **kw)
    for uav in range(4):
        s.add_agent(uav, subswarm=uav // 2)
    return s


def advance(s, flags=None, turns=None):
    g = s.grant()
    flags, turns = flags or {}, turns or {}
    acks = {u: Ack(g.tick + 1, flags.get(u, 0), turns.get(u, s.turns[u])) for u in s.live}
    return g, s.complete(acks)


def test_periodic_sync_lasts_its_duration():
    s = lockstep()
    modes = [advance(s)[0].mode for _ in range(12)]
    assert modes == [SYNC] * 3 + [WARP] * 7 + [SYNC] * 2


def test_a_sync_request_starts_a_sync_at_the_next_step():
    s = lockstep()
    for _ in range(4):
        advance(s)
    advance(s, flags={2: FLAG_SYNC_REQUESTED})
    assert [advance(s)[0].mode for _ in range(4)] == [SYNC, SYNC, SYNC, WARP]


def test_turn_sync_from_the_first_member_to_the_last():
    s = lockstep()
    for _ in range(4):
        advance(s)
    advance(s, flags={0: FLAG_WAYPOINT_REACHED}, turns={0: 1})
    assert advance(s)[0].mode == TURN_SYNC
    advance(s, turns={0: 1, 1: 1})
    assert s.grant().mode == WARP            # sub-swarm 0 is through; sub-swarm 1 never turned


def test_finished_agents_leave_the_schedule():
    s = lockstep()
    advance(s, flags={3: FLAG_FINISHED})
    g = s.grant()
    assert g.removed == [3] and 3 not in s.live


def test_warp_window_rolls_back_to_the_earliest_sync():
    s = lockstep(optimistic=True)
    for _ in range(3):
        advance(s)
    g = s.grant()
    assert (g.tick, g.mode, g.window) == (3, WARP, 7)        # up to the next periodic sync
    acks = {0: Ack(10, 0, 0), 1: Ack(6, FLAG_SYNC_REQUESTED, 0), 2: Ack(8, FLAG_SYNC_REQUESTED, 0),
            3: Ack(10, 0, 0)}
    outcome = s.complete(acks)
    assert outcome.next_tick == 6 and outcome.rollback and s.epoch == 1 and s.rollbacks == 1
    g = s.grant()
    assert (g.tick, g.mode, g.window, g.epoch) == (6, SYNC, 1, 1)
