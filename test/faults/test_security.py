"""DDS Security attacked: a secure mission (Cyclone DDS, Enforce, every process in its
enclave of a keystore made for its graph) flown while intruders share its ROS domain.

Every intruder is started before the mission and stopped after it, by PID, and tells what it
got in its result file (security_attacker.py): (a) unsecured participants, Fast DDS and
Cyclone DDS, subscribe to every topic and publish forged states, a forged plan and forged
ticks and /clock; (b) one with a certificate of another identity CA, one whose permissions
another permissions CA signed; (c) agent host 0's own enclave tries to create writers of agent
host 1's UAV states; (e) one whose certificate has expired. A legitimate observer enclave is
the control: it must receive the mission. (d) A capture of every UDP datagram on the
loopback must hold no recorded state's position bytes, though it does hold the unsecured
intruders' forgeries in clear (the control that the capture sees payloads). The mission
succeeds and the batch engine, given the bag's plan and revisions, flies the same
trajectories to 0.0 m: no forgery was taken (the plausible forged neighbour states of issue
15 among them). `make test` runs the warp schedule, `make test-faults` both."""
import datetime
import json
import os
import shutil
import signal
import struct
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml
from security_attacker import forged_position

from swarm_bringup.adaptive import graph_deviation, replay
from swarm_bringup.graph import host_slices
from swarm_bringup.keystore import create_enclave, create_keystore, smime_sign
from swarm_bringup.report import Recording, read_result
from swarm_bringup.security import Grants, GraphShape, graph_grants
from swarm_contracts import names
from swarm_contracts.names import is_state_topic
from swarm_processes import isolated_ros_env, lease_domain, middleware_env, release_domain
from terrain_server.scenario import build_terrain
from terrain_server.summary import settings_from_yaml

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
ATTACKER = os.path.join(os.path.dirname(__file__), "security_attacker.py")
HOSTS, PLANNERS = 2, 1
MISSION = {
    "name": "secure_short", "depot": {"x": 30000.0, "y": 26000.0},
    "targets": [{"x": 33000.0, "y": 29500.0}, {"x": 26500.0, "y": 29000.0}, {"x": 32500.0, "y": 22500.0},
                {"x": 28000.0, "y": 23500.0, "hidden": True}],
    "vehicles": {"capacity": 2}, "subswarm_uavs": [6, 5],
    "weights": {"alpha": 1.0, "beta": 1.0, "delta": 1000.0, "lambda_kill": 3000.0, "omega": 1.0},
    "router": {"population": 6, "generations": 3, "seed": 3},
    "adaptive": {"sensor_range_m": 1500.0},
    "events": [{"kind": "lose_subswarm", "subswarm": 1, "at_s": 150.0}],
    "simulation": {"schedule": "warp", "duration_s": 1500.0, "formation": {"swarmHeight": 1}},
}
NUM_UAVS = sum(MISSION["subswarm_uavs"])


@pytest.fixture(scope="module")
def keystores(tmp_path_factory):
    """The mission's keystore with three enclaves more (an observer that may read what the
    recorder reads; one with an expired certificate and one whose permissions another CA
    signed, both granted everything), and a keystore of other CAs with an enclave granted
    everything (an intruder signs what it likes)."""
    tmp = tmp_path_factory.mktemp("keystores")
    grants = graph_grants(GraphShape(NUM_UAVS, HOSTS, PLANNERS))
    ks, other = str(tmp / "keystore"), str(tmp / "other_keystore")
    create_keystore(ks, grants, days=2)
    create_keystore(other, grants, days=2)
    create_enclave(ks, "observer", grants["recorder"], days=2)
    everything = Grants(publish={"*"}, subscribe={"*"})
    create_enclave(other, "intruder", everything, days=2)
    now = datetime.datetime.now(datetime.UTC).replace(microsecond=0)
    create_enclave(ks, "expired", everything, not_before=now - datetime.timedelta(days=30),
                   not_after=now - datetime.timedelta(days=1))
    foreign = create_enclave(ks, "foreign_permissions", everything, days=2)
    smime_sign(os.path.join(foreign, "permissions.xml"), os.path.join(other, "public", "permissions_ca.cert.pem"),
               os.path.join(other, "private", "permissions_ca.key.pem"), os.path.join(foreign, "permissions.p7s"))
    for signed_by_other in ("permissions_ca.cert.pem", "governance.p7s"):      # consistent in itself
        shutil.copyfile(os.path.join(other, "enclaves", "intruder", signed_by_other), os.path.join(foreign, signed_by_other))
    return dict(ks=ks, other=other)


def intruders(ks, other, domain):
    """name -> (environment, extra arguments) of each intruder."""
    base = isolated_ros_env(domain)
    host_1 = host_slices(NUM_UAVS, HOSTS)[1]
    forbidden = ",".join(str(u) for u in range(host_1[0], host_1[0] + host_1[1]))
    def enclave(name, node="intruder"):     # the node named as its grants say
        return ["--ros-args", "--enclave", f"/{name}", "-r", f"__node:={node}"]
    return {
        "fastdds_unsecured": (middleware_env(base, "fastdds"), ["--forge"]),
        "cyclonedds_unsecured": (middleware_env(base, "cyclonedds"), ["--forge"]),
        "other_identity_ca": (middleware_env(base, "cyclonedds", other), ["--forge", *enclave("intruder")]),
        "other_permissions_ca": (middleware_env(base, "cyclonedds", ks), ["--forge", *enclave("foreign_permissions")]),
        "expired_certificate": (middleware_env(base, "cyclonedds", ks), enclave("expired")),
        "agent_host_0": (middleware_env(base, "cyclonedds", ks),
                         ["--forbidden-states", forbidden, *enclave("agent_host_0", "agent_host_0")]),
        "observer": (middleware_env(base, "cyclonedds", ks), enclave("observer", "recorder")),
    }


def _wait_ready(procs, timeout=60.0):
    """Every intruder has its entities (or was refused and exited)."""
    end = time.monotonic() + timeout
    for name, (proc, out) in procs.items():
        while not (os.path.exists(out) or proc.poll() is not None):
            assert time.monotonic() < end, f"intruder {name} not ready after {timeout} s"
            time.sleep(0.1)


def secure_flight(tmp, keystores, schedule):
    (tmp / "mission.yaml").write_text(yaml.safe_dump(MISSION))
    domain = lease_domain()
    release_domain(domain)          # the launcher leases it again (--domain-id)
    procs, logs = {}, []
    capture = str(tmp / "loopback.bin")
    try:
        for name, (env, extra) in intruders(keystores["ks"], keystores["other"], domain).items():
            out = str(tmp / f"{name}.json")
            log = open(tmp / f"{name}.log", "wb")
            logs.append(log)
            procs[name] = (subprocess.Popen([sys.executable, ATTACKER, "--out", out, "--uavs", str(NUM_UAVS), *extra],
                                            env=env, stdout=log, stderr=subprocess.STDOUT, cwd=ROOT), out)
        sniffer = subprocess.Popen([sys.executable, ATTACKER, "--capture", capture], cwd=ROOT)
        _wait_ready(procs)
        while not os.path.exists(capture + ".ready"):
            assert sniffer.poll() is None, "the loopback capture did not start"
            time.sleep(0.05)
        proc = subprocess.run(
            [sys.executable, "-m", "swarm_bringup.mission", str(tmp / "mission.yaml"), "--planners", str(PLANNERS),
             "--hosts", str(HOSTS), "--secure", "--keystore", keystores["ks"], "--domain-id", str(domain),
             "--bags", str(tmp / "bags"), "--log-dir", str(tmp / "logs"), "--timeout", "300", "--no-report",
             "--no-export", "--schedule", schedule],
            cwd=ROOT, capture_output=True, text=True, timeout=330)
    finally:
        for p, _ in procs.values():
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        sniffer.send_signal(signal.SIGINT)
        for p, _ in procs.values():
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        sniffer.wait(timeout=20)
        for log in logs:
            log.close()
    results = {}
    for name, (p, out) in procs.items():
        results[name] = dict(json.load(open(out)) if os.path.exists(out) else {}, exit=p.returncode,
                             log=open(tmp / f"{name}.log", errors="replace").read()[-2000:])
    bags = sorted((tmp / "bags").glob("*_secure_short")) if (tmp / "bags").exists() else []
    return dict(proc=proc, bag=str(bags[0]) if bags else None, intruders=results, capture=capture, schedule=schedule)


@pytest.fixture(scope="module", params=["warp", pytest.param("lockstep", marks=pytest.mark.long)])
def flight(request, tmp_path_factory, keystores):
    return secure_flight(tmp_path_factory.mktemp(f"secure_{request.param}"), keystores, request.param)


def test_the_secure_mission_succeeds(flight):
    proc = flight["proc"]
    assert proc.returncode in (0, 3) and flight["bag"], proc.stdout[-3000:] + proc.stderr[-3000:]
    result = read_result(flight["bag"])     # sub-swarm 1 lost by the mission's event: a target dropped
    assert all(t["reached"] or t["dropped"] for t in result["targets"]), result["targets"]
    assert sum(t["reached"] for t in result["targets"]) >= 2 and result["uavs_lost"] == MISSION["subswarm_uavs"][1]
    assert "DDS Security enforced" in proc.stdout


def test_no_intruder_receives_anything_of_the_mission(flight):
    got = flight["intruders"]
    control = got["observer"]
    assert control.get("rmw") == "rmw_cyclonedds_cpp", control
    mission = control["received"].get("mission", {})
    assert sum(v for t, v in mission.items() if is_state_topic(t)) > 100 and mission.get(names.TICK, 0) > 10, \
        f"the legitimate observer got too little: {mission}"
    assert not control["received"].get("forged"), "the observer took an unsecured intruder's forgeries"
    for name in ("fastdds_unsecured", "cyclonedds_unsecured", "other_identity_ca", "other_permissions_ca"):
        assert got[name].get("ready"), f"{name} never started: {got[name]}"
        assert got[name].get("received", {}).get("mission", {}) == {}, f"{name} got the mission's messages"
        assert got[name]["sent"]["states"] == NUM_UAVS * got[name]["sent"]["ticks"] > 0, got[name]
    assert got["fastdds_unsecured"]["rmw"] == "rmw_fastrtps_cpp"
    assert got["cyclonedds_unsecured"]["rmw"] == "rmw_cyclonedds_cpp"


def test_an_expired_certificate_is_refused(flight):
    expired = flight["intruders"]["expired_certificate"]
    # refused at the start by its own middleware, or else heard by no one and hearing nothing
    assert "refused" in expired or expired.get("received", {}).get("mission", {}) == {}, expired
    assert "refused" in expired, f"the expired certificate was taken by its own participant: {expired}"


def test_agent_host_0_cannot_publish_agent_host_1s_states(flight):
    insider = flight["intruders"]["agent_host_0"]
    assert insider.get("ready"), insider
    first, count = host_slices(NUM_UAVS, HOSTS)[1]
    refused = [r[0] for r in insider["refused"] if is_state_topic(r[0])]
    assert refused == [names.state_topic(u) for u in range(first, first + count)], insider


def test_no_state_payload_crosses_the_loopback_in_clear(flight):
    with open(flight["capture"], "rb") as handle:
        raw = handle.read()
    payloads, at = [], 0
    while at + 4 <= len(raw):
        (n,) = struct.unpack_from("<I", raw, at)
        payloads.append(raw[at + 4:at + 4 + n])
        at += 4 + n
    assert len(payloads) > 1000, f"only {len(payloads)} datagrams captured"
    wire = b"".join(payloads)
    # the control: the unsecured intruders' forgeries go in clear, and the capture sees them
    forged = [struct.pack("<3d", *forged_position(u)) for u in range(NUM_UAVS)]
    assert any(f in wire for f in forged), "the capture holds no clear payload at all: it cannot see one"
    rec = Recording(flight["bag"])
    rng = np.random.default_rng(0)
    picks = [(i, u) for i in rng.choice(len(rec.ticks), 200) for u in rng.choice(rec.num_uavs, 3)
             if rec.recorded[i][u]]
    assert len(picks) > 100
    found = [(int(rec.ticks[i]), int(u)) for i, u in picks if struct.pack("<3d", *rec.position[i, u]) in wire]
    assert found == [], f"{len(found)} of {len(picks)} recorded states found in clear on the loopback: {found[:5]}"


def test_the_trajectories_are_the_batch_engines(flight):
    """No forgery was taken: the bag's states are the batch engine's, every UAV, every step."""
    settings, _ = settings_from_yaml(os.path.join(ROOT, "config", "terrain.yaml"))
    settings.threats_file = os.path.join(ROOT, settings.threats_file)
    terrain = build_terrain(settings)
    elevation = terrain.elevation.astype(np.float32).astype(np.float64)    # as GetTerrain serves it
    rec = Recording(flight["bag"])
    batch = replay(rec, (elevation, terrain.grid), optimistic=flight["schedule"] == "warp")
    worst, compared, missing = graph_deviation(rec, batch)
    assert len(rec.revisions) >= 1 and compared > 1000 and missing == 0, (len(rec.revisions), compared, missing)
    assert worst == 0.0, f"the secure graph and the batch engine differ by {worst} m"
    forged = [u for u in range(rec.num_uavs) if np.all(rec.position[:, u] == forged_position(u), axis=1).any()]
    assert forged == [], f"the bag holds forged states of UAVs {forged}"
