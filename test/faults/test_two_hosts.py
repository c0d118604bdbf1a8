"""Two hosts: the planners in their own network namespace, joined to the default one by a
veth pair (made here, inside the test's sandbox), DDS discovery across that link (static
peers, UDP only so nothing crosses through shared memory); the terrain server and the router
in the default namespace. The plan equals the single-host plan. (The same over a lossy,
slow link: test_lossy_link.py.)"""
import os
import shutil
import subprocess

import pytest
from lossy_link import two_host_env
from test_planner_killed import plan_once, routes_of

from swarm_contracts import names

NS = f"swarm_ns_{os.getpid()}"
HOST_IP, NS_IP = "10.77.0.1", "10.77.0.2"
pytestmark = pytest.mark.netns


def sh(*cmd, ns=None):
    full = (["ip", "netns", "exec", ns] if ns else []) + list(cmd)
    subprocess.run(full, check=True, capture_output=True, timeout=30)


@pytest.fixture
def link():
    if os.geteuid() != 0 or not shutil.which("ip"):
        pytest.fail("needs root and iproute2 (ip) to build the two-host link")
    sh("ip", "netns", "add", NS)
    try:
        sh("ip", "link", "add", "swveth0", "type", "veth", "peer", "name", "swveth1")
        sh("ip", "link", "set", "swveth1", "netns", NS)
        sh("ip", "addr", "add", f"{HOST_IP}/24", "dev", "swveth0")
        sh("ip", "link", "set", "swveth0", "up")
        sh("ip", "addr", "add", f"{NS_IP}/24", "dev", "swveth1", ns=NS)
        sh("ip", "link", "set", "swveth1", "up", ns=NS)
        sh("ip", "link", "set", "lo", "up", ns=NS)
        yield NS
    finally:
        subprocess.run(["ip", "link", "del", "swveth0"], capture_output=True)
        subprocess.run(["ip", "netns", "del", NS], capture_output=True)


SPLIT = dict(env_local=lambda e: two_host_env(e, NS_IP), env_remote=lambda e: two_host_env(e, HOST_IP))


@pytest.fixture(scope="module")
def single(tmp_path_factory):
    return plan_once(tmp_path_factory.mktemp("single"))[0]


def test_planners_on_another_host(tmp_path, link, single):
    two, ready, _ = plan_once(tmp_path, planner_wrapper=("ip", "netns", "exec", link), **SPLIT)
    assert set(ready["pool"]["per_planner"]) == {names.planner_name(0), names.planner_name(1)}, ready   # both solved
    assert routes_of(two) == routes_of(single)
