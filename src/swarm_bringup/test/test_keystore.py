"""The DDS Security keystore (keystore.py) and the graph's least-privilege grants
(security.py), without DDS: who may publish what, the SROS2 layout and its modes, and the
refusals of a keystore whose CA, certificate, signature or key is wrong."""
import datetime
import os
import shutil
import stat
import xml.etree.ElementTree as ET
from dataclasses import replace

import pytest

from swarm_bringup.graph import host_slices
from swarm_bringup.keystore import (
    ENCLAVE_FILES,
    KeystoreError,
    check_enclave,
    check_keystore,
    create_enclave,
    create_keystore,
    main,
)
from swarm_bringup.security import EVERY_STATE, GraphShape, graph_grants
from swarm_contracts import names

SHAPE = GraphShape(num_uavs=10, hosts=2, planners=2)


def publishers_of(grants, dds_name):
    return sorted(name for name, g in grants.items() if dds_name in g.publish)


def test_each_topic_has_the_one_publisher_the_graph_says():
    grants = graph_grants(SHAPE)
    assert publishers_of(grants, "rt" + names.PLAN) == ["router"]
    assert publishers_of(grants, "rt" + names.REVISIONS) == ["router"]
    for name in (names.TICK, names.CLOCK, names.LOST, names.ROLLBACK):
        assert publishers_of(grants, "rt" + name) == ["sim_clock"], name
    assert publishers_of(grants, "rt" + names.RESULT) == ["recorder"]
    assert publishers_of(grants, "rt" + names.TERRAIN_MARKERS) == ["terrain_server"]
    assert publishers_of(grants, f"rr{names.GET_TERRAIN}Reply") == ["terrain_server"]
    for k, (first, count) in enumerate(host_slices(SHAPE.num_uavs, SHAPE.hosts)):
        for uav in range(SHAPE.num_uavs):
            expected = [f"agent_host_{k}"] if first <= uav < first + count else []
            if expected:
                assert publishers_of(grants, "rt" + names.state_topic(uav)) == expected, uav
    assert not any("*" in p for g in grants.values() for p in g.publish if p.startswith("rt/"))   # no wildcard writer
    consensus = graph_grants(replace(SHAPE, consensus=True))       # the leads decide in flight: the world node
    assert publishers_of(consensus, "rt" + names.REVISIONS) == publishers_of(consensus, "rt" + names.CHECKPOINT) \
        == ["world"] and publishers_of(consensus, "rt" + names.PLAN) == ["router"]
    assert publishers_of(grants, "rt" + names.CHECKPOINT) == ["router"] and "world" not in grants


def test_planners_serve_only_their_own_actions_and_the_recorder_only_reads():
    grants = graph_grants(SHAPE)
    goal = f"rq{names.planner_action('planner_1', names.PLAN_TRIPLETS)}/_action/send_goalRequest"
    assert "planner_1" in [n for n, g in grants.items() if goal in g.subscribe]
    assert goal not in grants["planner_0"].subscribe and goal in grants["router"].publish
    recorder = grants["recorder"]
    assert {p for p in recorder.publish if p.startswith("rt/")} == {
        "rt" + names.RESULT, "rt" + names.PROCESS_STATUS, "rt/rosout", "rt/parameter_events"}
    for k in range(SHAPE.hosts):
        host = grants[f"agent_host_{k}"]
        assert "rt" + EVERY_STATE in host.subscribe and "rt" + names.PLAN not in host.publish


@pytest.fixture(scope="module")
def keystore(tmp_path_factory):
    path = str(tmp_path_factory.mktemp("ks") / "keystore")
    create_keystore(path, graph_grants(SHAPE), days=2)
    return path


def test_the_keystore_has_the_sros2_layout_private_keys_closed(keystore):
    for which in ("identity_ca", "permissions_ca"):
        assert os.path.isfile(os.path.join(keystore, "public", f"{which}.cert.pem"))
        assert stat.S_IMODE(os.stat(os.path.join(keystore, "private", f"{which}.key.pem")).st_mode) == 0o600
    assert stat.S_IMODE(os.stat(os.path.join(keystore, "private")).st_mode) == 0o700
    for name in graph_grants(SHAPE):
        where = os.path.join(keystore, "enclaves", name)
        assert all(os.path.isfile(os.path.join(where, f)) for f in ENCLAVE_FILES), name
        assert stat.S_IMODE(os.stat(os.path.join(where, "key.pem")).st_mode) == 0o600
        assert stat.S_IMODE(os.stat(where).st_mode) == 0o700
    check_keystore(keystore, graph_grants(SHAPE))


def test_the_permissions_grant_exactly_the_role_and_deny_the_rest(keystore):
    grants = graph_grants(SHAPE)["sim_clock"]
    doc = ET.parse(os.path.join(keystore, "enclaves", "sim_clock", "permissions.xml")).getroot()
    grant = doc.find("permissions/grant")
    assert grant.findtext("subject_name") == "CN=/sim_clock" and grant.findtext("default") == "DENY"
    assert {t.text for t in grant.findall("allow_rule/publish/topics/topic")} == grants.publish
    assert {t.text for t in grant.findall("allow_rule/subscribe/topics/topic")} == grants.subscribe


def _copy(keystore, tmp_path):
    copy = str(tmp_path / "copy")
    shutil.copytree(keystore, copy)
    return copy


def test_permissions_signed_by_another_ca_are_refused_naming_the_file(keystore, tmp_path):
    copy = _copy(keystore, tmp_path)
    other = str(tmp_path / "other")
    create_keystore(other, {"router": graph_grants(SHAPE)["router"]}, days=2)
    shutil.copyfile(os.path.join(other, "enclaves", "router", "permissions.p7s"),
                    os.path.join(copy, "enclaves", "router", "permissions.p7s"))
    with pytest.raises(KeystoreError, match=r"enclaves/router/permissions.p7s: not signed by the permissions CA"):
        check_keystore(copy, graph_grants(SHAPE))
    # and a certificate of the other identity CA
    shutil.copyfile(os.path.join(other, "enclaves", "router", "cert.pem"), os.path.join(copy, "enclaves", "sim_clock",
                                                                                         "cert.pem"))
    with pytest.raises(KeystoreError, match=r"enclaves/sim_clock/cert.pem: not a valid certificate of the identity CA"):
        check_enclave(copy, "sim_clock")


def test_an_expired_certificate_a_wrong_ca_copy_and_an_open_key_are_refused(keystore, tmp_path):
    copy = _copy(keystore, tmp_path)
    now = datetime.datetime.now(datetime.UTC).replace(microsecond=0)
    create_enclave(copy, "expired", graph_grants(SHAPE)["recorder"], not_before=now - datetime.timedelta(days=9),
                   not_after=now - datetime.timedelta(days=1))
    with pytest.raises(KeystoreError, match=r"enclaves/expired/cert.pem: .*expired"):
        check_enclave(copy, "expired")
    os.chmod(os.path.join(copy, "enclaves", "router", "key.pem"), 0o644)
    with pytest.raises(KeystoreError, match=r"enclaves/router/key.pem: private key readable by others"):
        check_enclave(copy, "router")
    with open(os.path.join(copy, "enclaves", "planner_0", "identity_ca.cert.pem"), "a") as handle:
        handle.write("\n")
    with pytest.raises(KeystoreError, match=r"enclaves/planner_0/identity_ca.cert.pem: not the keystore's identity ca"):
        check_enclave(copy, "planner_0")
    os.remove(os.path.join(copy, "enclaves", "terrain_server", "governance.p7s"))
    with pytest.raises(KeystoreError, match=r"enclaves/terrain_server/governance.p7s: missing"):
        check_enclave(copy, "terrain_server")


def test_the_command_makes_a_keystore_for_a_mission_and_refuses_a_second(tmp_path, capsys):
    root = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
    mission = os.path.join(root, "config", "missions", "default.yaml")
    path = str(tmp_path / "ks")
    assert main(["create", path, "--mission", mission, "--hosts", "3", "--planners", "1", "--days", "1"]) == 0
    assert os.path.isdir(os.path.join(path, "enclaves", "agent_host_2"))
    assert not os.path.exists(os.path.join(path, "enclaves", "planner_1"))
    assert main(["create", path, "--mission", mission]) == 2
    assert "a keystore is already there" in capsys.readouterr().err
    # checked for another graph: the enclave it lacks is named
    assert main(["check", path, "--mission", mission, "--hosts", "3", "--planners", "2"]) == 2
    assert "enclaves/planner_1/cert.pem: missing" in capsys.readouterr().err
