"""Fault: a rogue publisher on neighbours' state topics. On the simulation's own progress
(each new state of its victims) it sends malformed states on the topics of a few UAVs, ten
for each step they take: NaN and infinite positions, another UAV's id, ticks far in the
future, epochs the clock never granted, carried neighbours outside the swarm (ticks long
past, below what any step or rollback can use, are dropped as stale: test_agent_core.py).
The agents neither crash nor fly into them: they drop and count every one
(one log line per offender and kind), no UAV is declared lost, and every UAV at every step
equals the batch engine's fault-free run. A forged state that is plausible in every field (its
topic's id, finite, a tick and epoch in range) cannot be told from the real one by its
content: a new subscription is sent both writers' histories in either order. That needs
authenticated publishers: DDS Security, whose attack tests (test_security.py) count 0 such
forgeries taken. `make test` runs a few rogue steps, `make
test-faults` the whole run."""
import math
import os

import numpy as np
import yaml

from swarm_bringup.swarm_graph import deviation_from_batch, run_swarm_graph
from swarm_contracts import names
from swarm_contracts.qos import state_qos
from uav_agent import state_codec
from uav_agent.batch import run_batch
from uav_agent.formation import load_formation
from uav_agent.scenarios import load_routes, thesis_routes
from uav_agent.swarm import build_swarm

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCALE = float(os.environ.get("SWARM_FUZZ_SCALE", "1"))
NUM_UAVS = 24
SIZES = [8, 4, 4, 4, 4]
DURATION_S = 60.0
OVERRIDES = {"NumInitUavs": NUM_UAVS, "swarmHeight": 2}
VICTIMS = [0, 1, 2, 8]              # lead sub-swarm and the next: every one somebody's neighbour
ROGUE_STEPS = max(3, int(100 * SCALE))
RATE = 10                           # bogus states per victim and step it takes


def bogus_states(uav, tick, epoch):
    """(kind, serialized state) of every malformed kind, for topic uav_<uav> at `tick`."""
    def state(uav_id=uav, tick=tick, epoch=epoch, pos=(100.0, 200.0, 300.0), ids=(3,), carried=((1.0, 2.0, 3.0),)):
        return state_codec.write(uav_id, tick, epoch, 0, *pos, 0.0, 0.0, 0.0, 0.0, 0.0, 30.0, 0, 1, 0,
                                 np.array(ids), np.array(carried, dtype=float).reshape(len(ids), 3))
    return [("position not finite", state(pos=(math.nan, 0.0, 0.0))),
            ("position not finite", state(pos=(0.0, math.inf, -math.inf))),
            ("uav_id is not the topic's", state(uav_id=(uav + 5) % NUM_UAVS)),
            ("tick beyond any window", state(tick=tick + 1_000_000)),
            ("epoch beyond any grant", state(epoch=epoch + 1_000_000)),
            ("carried neighbour not in the swarm or not finite", state(ids=(NUM_UAVS + 7,))),
            ("carried neighbour not in the swarm or not finite", state(carried=((math.nan, 0.0, 0.0),)))]


class Rogue:
    """Follows the victims' own states: for each new step of a victim, RATE bogus states on its
    topic (of every kind in turn), for the first ROGUE_STEPS steps of each victim."""

    def __init__(self, node):
        from swarm_msgs.msg import UavState
        self.pubs = {u: node.create_publisher(UavState, names.state_topic(u), state_qos(128)) for u in VICTIMS}
        self.subs = [node.create_subscription(UavState, names.state_topic(u), lambda d, u=u: self.on_state(u, d),
                                              state_qos(1024), raw=True) for u in VICTIMS]
        self.last = {u: -1 for u in VICTIMS}
        self.steps = {u: 0 for u in VICTIMS}
        self.sent = {}
        self.ours = set()       # what we sent: our own writer's states come back to our reader

    def ready(self):
        """Matched with every victim's own writer (the clock may start)."""
        return all(s.get_publisher_count() >= 1 for s in self.subs)

    def on_state(self, uav, data):
        head = state_codec.read_tick(data)
        if data in self.ours or head is None or head[0] <= self.last[uav]:
            return                               # one of ours, or a step already answered
        self.last[uav] = head[0]
        if self.steps[uav] >= ROGUE_STEPS:
            return
        self.steps[uav] += 1
        kinds = bogus_states(uav, head[0], head[1])
        for k in range(RATE):    # each step starts at another kind: the last kinds sent vary
            kind, bogus = kinds[(self.steps[uav] * RATE + k) % len(kinds)]
            self.ours.add(bogus)
            self.pubs[uav].publish(bogus)
            self.sent[kind] = self.sent.get(kind, 0) + 1


def test_rogue_neighbour_states_are_dropped_and_change_nothing(tmp_path):
    routes = thesis_routes(trunk_m=500.0, leg_m=700.0, legs=5, zigzag_deg=45.0)
    routes_file = tmp_path / "routes.yaml"
    routes_file.write_text(yaml.safe_dump({"routes": [
        {"waypoints": r.tolist(), "num_uavs": n} for r, n in zip(routes, SIZES)]}))
    formation = load_formation(os.path.join(ROOT, "config", "formation.yaml"), OVERRIDES)
    loaded, sizes = load_routes(str(routes_file))
    batch = run_batch(build_swarm(formation, loaded, None, sizes), DURATION_S)
    rogues = []
    run = run_swarm_graph(NUM_UAVS, DURATION_S, str(routes_file), str(tmp_path / "logs"), schedule="warp",
                          hosts=2, overrides=list(OVERRIDES.items()), timeout_s=300.0,
                          attach=lambda node: rogues.append(Rogue(node)) or rogues[0].ready)
    rogue = rogues[0]
    assert min(rogue.steps.values()) == ROGUE_STEPS and set(rogue.sent) == {kind for kind, _ in bogus_states(0, 0, 0)}
    assert max(rogue.last.values()) <= max(batch.track.ticks)    # it followed the victims' steps, not its own states
    assert run.clock_summary["lost"] == []
    worst, missing = deviation_from_batch(run.positions, batch.track, NUM_UAVS)
    assert not missing, f"{len(missing)} states never seen, first {missing[:5]}"
    assert worst <= 1e-6, f"the rogue moved the swarm by {worst} m"
    assert sorted(run.host_done) == [names.agent_host_name(k) for k in range(2)], run.host_done   # both ended cleanly
    dropped = {}
    for said in run.host_done.values():                # what each host counted, as it said at its end
        for kind, count in said["rejected"].items():
            dropped[kind] = dropped.get(kind, 0) + count
    # and logged once per offender and kind, not per state
    offences = sum(text.count("dropping bogus states on") for label, text in run.logs.items() if names.AGENT_HOST in label)
    bogus = set(rogue.sent)
    assert set(dropped) == bogus, dropped       # every bogus kind seen and dropped, nothing else
    assert 0 < offences <= len(VICTIMS) * len(bogus) * NUM_UAVS    # a line per offender and kind, not per state
