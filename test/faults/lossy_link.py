"""The emulated link between two hosts (tools/link_emulator.py) as a context manager for the
fault tests, and the DDS settings of a node on either side of it."""
import json
import os
import select
import signal
import subprocess
import sys
from contextlib import contextmanager
from dataclasses import dataclass, field

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
EMULATOR = os.path.join(ROOT, "tools", "link_emulator.py")
MISSING = ("/dev/net/tun", "TUNSETIFF", "netns")      # what the machine may lack: a skip, not a failure


@dataclass
class Link:
    namespace: str              # the far host: run its processes under `wrapper`
    local_ip: str
    remote_ip: str
    counts: dict = field(default_factory=dict)      # what the emulator forwarded and dropped

    @property
    def wrapper(self):
        return ("ip", "netns", "exec", self.namespace)

    def env_local(self, env):
        return two_host_env(env, self.remote_ip, LOSSY_LINK_PROFILE)

    def env_remote(self, env):
        return two_host_env(env, self.local_ip, LOSSY_LINK_PROFILE)

    def place(self, remote_labels):
        """A run_swarm_graph `place`: the processes named in remote_labels on the far host."""
        def place(label, env):
            if label in remote_labels:
                return self.env_remote(env), self.wrapper
            return self.env_local(env), ()
        return place


LOSSY_LINK_PROFILE = os.path.join(ROOT, "config", "fastdds", "lossy_link.xml")


def two_host_env(env, peer, profile=None):
    """DDS discovery across the link (static peer, unicast) and UDP only, so that nothing
    crosses through shared memory; with `profile`, Fast DDS's transport (UDP, frame-sized
    datagrams) and timing from that XML file."""
    env = dict(env)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "SUBNET"
    env["ROS_STATIC_PEERS"] = peer
    if profile:
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = profile
        env.pop("FASTDDS_BUILTIN_TRANSPORTS", None)
    else:
        env["FASTDDS_BUILTIN_TRANSPORTS"] = "UDPv4"
    return env


@contextmanager
def lossy_link(loss, delay_ms, jitter_ms, seed=1, ready_timeout=30.0):
    """Start the emulator; yield its Link; stop it and fill Link.counts. Skips the test, with
    the reason, where this machine has no TAP devices or network namespaces."""
    if os.geteuid() != 0:
        pytest.skip("the link emulator needs root (network namespaces, TAP devices)")
    proc = subprocess.Popen([sys.executable, EMULATOR, "--loss", str(loss), "--delay-ms", str(delay_ms),
                             "--jitter-ms", str(jitter_ms), "--seed", str(seed)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    ready, _, _ = select.select([proc.stdout], [], [], ready_timeout)
    line = proc.stdout.readline() if ready else ""
    if not line.startswith("ready "):
        proc.kill()
        err = proc.communicate(timeout=30)[1].strip()
        if any(word in err for word in MISSING):
            pytest.skip(f"no emulated link on this machine: {err}")
        raise RuntimeError(f"link emulator did not start: {err or 'no ready line'}")
    _, namespace, local_ip, remote_ip = line.split()
    link = Link(namespace, local_ip, remote_ip)
    try:
        yield link
    finally:
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=30)
        lines = out.strip().splitlines()
        link.counts = json.loads(lines[-1]) if lines and lines[-1].startswith("{") else {"error": err}
