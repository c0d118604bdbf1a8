"""Two hosts joined by an emulated lossy, slow link (tools/link_emulator.py: TAP devices and a
forwarding process, since this kernel has no netem), with DDS across it:
(a) the planners on the far side, 10 % loss: the plan equals the single-host plan;
(b) the swarm itself split across the hosts (the clock, the observer and one agent host
    here, the other agent host on the far side), 10 % loss and 20 +- 10 ms delay: every UAV
    at every step equals the batch engine and no UAV is declared lost. The wall-time cost
    of the loss is printed (the same split over a clean link and over a slow one beside it).
Both sides use config/fastdds/lossy_link.xml (reliable writers' heartbeat every 50 ms instead
of Fast DDS's 3 s): without it a lock-stepped step that lost a datagram waited seconds, and
the same 60 s run took 302 s with 4 UAVs declared lost."""
import json
import os
import subprocess
import sys

import pytest
import yaml
from lossy_link import Link, lossy_link
from test_planner_killed import plan_once, routes_of

from swarm_bringup.swarm_graph import deviation_from_batch, run_swarm_graph
from swarm_contracts import names
from uav_agent.batch import run_batch
from uav_agent.formation import load_formation
from uav_agent.scenarios import load_routes, thesis_routes
from uav_agent.swarm import build_swarm

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
pytestmark = pytest.mark.netns

NUM_UAVS = 24
SIZES = [8, 4, 4, 4, 4]
DURATION_S = 60.0
OVERRIDES = {"NumInitUavs": NUM_UAVS, "swarmHeight": 2}


def test_planners_across_a_lossy_link(tmp_path):
    (tmp_path / "single").mkdir()
    single = plan_once(tmp_path / "single")[0]
    with lossy_link(0.10, 20.0, 10.0) as link:
        (tmp_path / "lossy").mkdir()
        lossy, ready, _ = plan_once(tmp_path / "lossy", env_local=link.env_local, env_remote=link.env_remote,
                                    planner_wrapper=link.wrapper)
    print(f"link: {link.counts}")
    assert set(ready["pool"]["per_planner"]) == {names.planner_name(0), names.planner_name(1)}, ready   # both solved
    assert link.counts["out_dropped"] > 0 and link.counts["in_dropped"] > 0
    assert routes_of(lossy) == routes_of(single)


def split_run(tmp, name, loss, delay_ms, jitter_ms):
    """One split run over a fresh link. The graph runs in a child process: Fast DDS reads its
    XML profile once per process, at its first participant, and this test process may have
    made one before (an earlier test); the observer must speak the far side's transport."""
    with lossy_link(loss, delay_ms, jitter_ms) as link:
        child = subprocess.run([sys.executable, __file__, str(tmp / name), link.namespace, link.local_ip,
                                link.remote_ip], capture_output=True, text=True, timeout=600)
    assert child.returncode == 0, child.stdout[-2000:] + child.stderr[-4000:]
    return json.loads(child.stdout.strip().splitlines()[-1]), link.counts


def fly_split(log_dir, namespace, local_ip, remote_ip):
    """In the child: the batch reference, then the graph with agent_host_1 on the far side."""
    routes = thesis_routes(trunk_m=500.0, leg_m=700.0, legs=5, zigzag_deg=45.0)
    routes_file = os.path.join(log_dir, "routes.yaml")
    os.makedirs(log_dir, exist_ok=True)
    with open(routes_file, "w") as handle:
        yaml.safe_dump({"routes": [{"waypoints": r.tolist(), "num_uavs": n} for r, n in zip(routes, SIZES)]}, handle)
    formation = load_formation(os.path.join(ROOT, "config", "formation.yaml"), OVERRIDES)
    loaded, sizes = load_routes(routes_file)
    batch = run_batch(build_swarm(formation, loaded, None, sizes), DURATION_S)
    link = Link(namespace, local_ip, remote_ip)
    run = run_swarm_graph(NUM_UAVS, DURATION_S, routes_file, log_dir, schedule="warp", hosts=2,
                          overrides=list(OVERRIDES.items()), timeout_s=300.0, place=link.place({"agent_host_1"}))
    worst, missing = deviation_from_batch(run.positions, batch.track, NUM_UAVS)
    return dict(wall_s=run.wall_s, lost=run.clock_summary["lost"], worst_m=worst, missing=missing[:5],
                missing_count=len(missing))


def test_swarm_split_across_a_lossy_link_equals_the_batch_engine(tmp_path):
    clean, _ = split_run(tmp_path, "clean", 0.0, 0.0, 0.0)
    slow, _ = split_run(tmp_path, "slow", 0.0, 20.0, 10.0)
    lossy, counts = split_run(tmp_path, "lossy", 0.10, 20.0, 10.0)
    print(f"split swarm, {NUM_UAVS} UAVs x {DURATION_S:.0f} s: wall {clean['wall_s']:.1f} s over a clean "
          f"link, {slow['wall_s']:.1f} s with 20 +- 10 ms delay, {lossy['wall_s']:.1f} s with 10 % loss and that "
          f"delay; link {counts}")
    assert counts["out_dropped"] > 0 and counts["in_dropped"] > 0
    for run in (clean, slow, lossy):
        assert run["lost"] == []
        assert not run["missing_count"], f"{run['missing_count']} states never seen, first {run['missing']}"
        assert run["worst_m"] <= 1e-6, f"graph and batch differ by {run['worst_m']} m"


if __name__ == "__main__":
    print(json.dumps(fly_split(*sys.argv[1:5])))


def test_a_killed_emulator_leaves_nothing_the_next_one_does_not_clean(tmp_path):
    import signal

    from lossy_link import EMULATOR
    with lossy_link(0.0, 0.0, 0.0):
        pass                                        # skips here where TAP or namespaces are missing
    first = subprocess.Popen([sys.executable, EMULATOR, "--loss", "0"], stdout=subprocess.PIPE, text=True)
    namespace = first.stdout.readline().split()[1]
    first.send_signal(signal.SIGKILL)               # no clean-up: its namespace stays behind
    first.wait(timeout=30)
    listed = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
    assert namespace in listed
    with lossy_link(0.0, 0.0, 0.0):
        listed = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
        assert namespace not in listed              # removed by the next emulator at its start
    assert not [n for n in subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout.split()
                if n.startswith("swlink_")]         # and that one cleaned up after itself
