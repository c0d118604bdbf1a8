#!/usr/bin/env python3
"""A lossy, slow network link between two hosts on this machine, for the fault tests.

This kernel has no netem qdisc, so loss and delay come from this process instead: it makes
a network namespace (the far host) and two TAP devices, one here and one moved into that
namespace, and forwards every Ethernet frame from one device to the other, dropping a
seeded fraction of them and delivering the rest after a delay with jitter (each direction
keeps its order, as a link's queue does). It prints `ready NAMESPACE` once the link is up,
forwards until SIGTERM or SIGINT, then prints (and with --stats writes) what it forwarded
and dropped as JSON, and deletes its namespace. A namespace left behind by an emulator that
was killed (SIGKILL: no clean-up) is deleted by the next one at its start.

Needs root and /dev/net/tun. Usage:
  link_emulator.py [--loss 0.1] [--delay-ms 20] [--jitter-ms 10] [--seed 1] [--stats FILE]
"""
import argparse
import fcntl
import heapq
import json
import os
import random
import select
import signal
import struct
import subprocess
import sys
import time

from swarm_contracts.exits import EXIT_BAD_INPUT

TUNSETIFF = 0x400454CA
IFF_TAP = 0x0002
IFF_NO_PI = 0x1000
PREFIX = "swlink_"              # namespaces of this tool: PREFIX + the emulator's pid
LOCAL_IP, REMOTE_IP = "10.78.0.1", "10.78.0.2"
MAX_FRAME = 65536


class LinkError(RuntimeError):
    pass


def ip(*args, ns=None):
    cmd = ["ip"] + (["-n", ns] if ns else []) + list(args)
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=30)
    if done.returncode != 0:
        raise LinkError(f"`{' '.join(cmd)}` failed: {done.stderr.strip()}")
    return done.stdout


def remove_stale_namespaces():
    """Delete the namespaces of emulators that no longer run (killed before their clean-up)."""
    removed = []
    for line in ip("netns", "list").splitlines():
        name = line.split()[0] if line.strip() else ""
        if not name.startswith(PREFIX) or not name[len(PREFIX):].isdigit():
            continue
        pid = int(name[len(PREFIX):])
        try:
            os.kill(pid, 0)
            continue                         # its emulator still runs
        except ProcessLookupError:
            pass
        except PermissionError:
            continue
        subprocess.run(["ip", "netns", "del", name], capture_output=True, timeout=30)
        removed.append(name)
    return removed


def open_tap(name):
    try:
        fd = os.open("/dev/net/tun", os.O_RDWR | os.O_NONBLOCK)
    except OSError as exc:
        raise LinkError(f"/dev/net/tun: {exc.strerror}") from None
    try:
        fcntl.ioctl(fd, TUNSETIFF, struct.pack("16sH", name.encode(), IFF_TAP | IFF_NO_PI))
    except OSError as exc:
        os.close(fd)
        raise LinkError(f"TUNSETIFF {name}: {exc.strerror}") from None
    return fd


class Link:
    """The two TAP devices and the namespace; forward() moves the frames."""

    def __init__(self, loss, delay_s, jitter_s, seed):
        if not 0.0 <= loss < 1.0 or delay_s < 0.0 or not 0.0 <= jitter_s <= delay_s:
            raise LinkError(f"loss must be in [0, 1) and 0 <= jitter <= delay (loss {loss}, "
                            f"delay {delay_s * 1e3} ms, jitter {jitter_s * 1e3} ms)")
        self.loss, self.delay, self.jitter = loss, delay_s, jitter_s
        self.rng = random.Random(seed)
        self.namespace = f"{PREFIX}{os.getpid()}"
        self.names = (f"swl{os.getpid()}a", f"swl{os.getpid()}b")
        self.fds = ()
        self.counts = {d: dict(frames=0, dropped=0, forwarded=0, queue_full=0) for d in ("out", "in")}

    def open(self):
        ip("netns", "add", self.namespace)
        self.fds = tuple(open_tap(name) for name in self.names)
        local, remote = self.names
        ip("link", "set", remote, "netns", self.namespace)
        ip("addr", "add", f"{LOCAL_IP}/24", "dev", local)
        ip("link", "set", local, "up")
        ip("addr", "add", f"{REMOTE_IP}/24", "dev", remote, ns=self.namespace)
        ip("link", "set", remote, "up", ns=self.namespace)
        ip("link", "set", "lo", "up", ns=self.namespace)

    def close(self):
        for fd in self.fds:
            os.close(fd)                     # a TAP device goes with its last descriptor
        self.fds = ()
        subprocess.run(["ip", "netns", "del", self.namespace], capture_output=True, timeout=30)

    def forward(self, stop):
        """Forward frames until stop() is true."""
        local, remote = self.fds
        pending = []                         # (due, sequence, descriptor, direction, frame)
        last_due = {local: 0.0, remote: 0.0}
        sequence = 0
        while not stop():
            now = time.monotonic()
            wait = min(0.2, max(0.0, pending[0][0] - now)) if pending else 0.2
            readable, _, _ = select.select([local, remote], [], [], wait)
            now = time.monotonic()
            for fd in readable:
                out, direction = (remote, "out") if fd == local else (local, "in")
                while True:
                    try:
                        frame = os.read(fd, MAX_FRAME)
                    except BlockingIOError:
                        break
                    count = self.counts[direction]
                    count["frames"] += 1
                    if self.rng.random() < self.loss:
                        count["dropped"] += 1
                        continue
                    due = max(last_due[out], now + self.delay + self.rng.uniform(-self.jitter, self.jitter))
                    last_due[out] = due
                    heapq.heappush(pending, (due, sequence, out, direction, frame))
                    sequence += 1
            now = time.monotonic()
            while pending and pending[0][0] <= now:
                _, _, out, direction, frame = heapq.heappop(pending)
                try:
                    os.write(out, frame)
                    self.counts[direction]["forwarded"] += 1
                except OSError:              # the device's queue is full, or it went down
                    self.counts[direction]["queue_full"] += 1


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--loss", type=float, default=0.1, help="fraction of frames dropped")
    parser.add_argument("--delay-ms", type=float, default=20.0)
    parser.add_argument("--jitter-ms", type=float, default=10.0, help="uniform, +- this much")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--stats", help="also write the counts (JSON) to this file")
    args = parser.parse_args()
    stopping = []
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda *_: stopping.append(True))
    link = None
    try:
        stale = remove_stale_namespaces()
        link = Link(args.loss, args.delay_ms / 1e3, args.jitter_ms / 1e3, args.seed)
        link.open()
    except LinkError as exc:
        if link:
            link.close()
        print(f"link_emulator: error: {exc}", file=sys.stderr, flush=True)
        sys.exit(EXIT_BAD_INPUT)
    try:
        if stale:
            print(f"link_emulator: removed stale namespaces {', '.join(stale)}", file=sys.stderr, flush=True)
        print(f"ready {link.namespace} {LOCAL_IP} {REMOTE_IP}", flush=True)
        link.forward(lambda: bool(stopping))
    finally:
        link.close()
        report = dict(loss=args.loss, delay_ms=args.delay_ms, jitter_ms=args.jitter_ms, seed=args.seed,
                      **{f"{d}_{k}": v for d, c in link.counts.items() for k, v in c.items()})
        if args.stats:
            with open(args.stats, "w") as handle:
                json.dump(report, handle)
        print(json.dumps(report), flush=True)


if __name__ == "__main__":
    main()
