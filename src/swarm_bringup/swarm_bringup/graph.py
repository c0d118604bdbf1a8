"""The processes of a node graph and the node in this process that watches them, one class
for the mission launcher (swarm_bringup.mission) and the test harness (swarm_graph): start
each process (its log file, its host's environment and wrapper), spin until a condition
holds while failing with the log of any process that dies unexpectedly, kill one on purpose
(chaos) and stop them all by PID. Also the agent hosts' and the clock's command lines, which
both build alike."""
import math
import os
import time

from swarm_contracts import names
from swarm_processes import NodeProcess, enclave_args


def log_tail(proc) -> str:
    """The end of a process's log, for an error that names the process."""
    return f"its log ({proc.log_path}):\n{proc.log_text()[-4000:]}"


class Graph:
    """error: the exception class raised (the launcher's MissionFailed, else RuntimeError);
    say(text): where "started ..." and "stopped ..." lines go (None: nowhere); spin(timeout_sec):
    how the watching node is spun (default rclpy.spin_once of self.node)."""

    def __init__(self, env, log_dir, timeout, error=RuntimeError, say=None, what="the mission"):
        self.env = env
        self.log_dir = log_dir
        self.timeout = timeout
        self.deadline = time.monotonic() + timeout
        self.error = error
        self.say = say or (lambda text: None)
        self.what = what
        self.procs = []
        self.killed = set()             # processes killed on purpose (chaos)
        self.expendable = set()         # processes nothing needs any more: their end is told, not a failure
        self.told_gone = set()
        self.node = None
        self.spin = None                # spin(timeout_sec); None: rclpy.spin_once of self.node
        self.spin_s = 0.1

    def start(self, package, executable, args, name=None, env=None, wrapper=(), cwd=None, enclave=None):
        """enclave: its DDS Security enclave where the environment enables security (default:
        its name, the enclaves of security.graph_grants)."""
        label = name or executable
        env = env or self.env
        secure = enclave_args(env, enclave or label)
        if secure:
            args = [*args, "--ros-args", *secure]
        proc = NodeProcess(package, executable, args, env=env,
                           log_path=os.path.join(self.log_dir, f"{label}.log"), cwd=cwd, wrapper=wrapper)
        proc.name = label
        self.procs.append(proc)
        self.say(f"started {label} (pid {proc.pid})")
        return proc

    def check(self, allowed_exits=()):
        """Raise with the log of any process that died (except those allowed to finish with 0)."""
        for p in self.procs:
            code = p.proc.poll()
            if code is not None and p in self.expendable:
                if p not in self.told_gone:
                    self.told_gone.add(p)
                    self.say(f"{p.name} (pid {p.pid}) exited with status {code}; nothing needs it any more")
                continue
            if code is not None and p not in self.killed and (p not in allowed_exits or code != 0):
                raise self.error(f"{p.name} (pid {p.pid}) exited with status {p.proc.returncode}; {log_tail(p)}")
        if time.monotonic() > self.deadline:
            raise self.error(f"{self.what} exceeded its time-out ({self.timeout:.0f} s)")

    def spin_until(self, done, what, timeout, allowed_exits=(), proc=None):
        """Spin until done(); on timeout, fail with `proc`'s log if given (the process waited for)."""
        import rclpy
        spin = self.spin or (lambda timeout_sec: rclpy.spin_once(self.node, timeout_sec=timeout_sec))
        end = time.monotonic() + timeout
        while not done():
            spin(timeout_sec=self.spin_s)
            self.check(allowed_exits)
            if time.monotonic() > end:
                log = f"; {log_tail(proc)}" if proc is not None else ""
                raise self.error(f"{what}: not ready after {timeout:.0f} s{log}")

    def kill(self, proc, why):
        self.killed.add(proc)
        proc.kill()
        self.say(f"chaos: killed {proc.name} (pid {proc.pid}, SIGKILL) {why}")

    def stop_all(self):
        for p in reversed(self.procs):
            code = p.stop()
            self.say(f"stopped {p.name} (pid {p.pid}, exit {code})")


RECORD_STEPS_MARGIN = 64    # states beyond one per step of the run (rollbacks publish some ticks again)


def record_history_depth(duration_s, step_s=0.1):
    """Each agent's state history in a recorded run: every state of the run (one a step,
    steps of at least step_s) and a margin. A reliable KEEP_LAST writer overwrites what a
    lagging reader (the recorder, an observer) has not taken yet, and the recorder's replay
    of a missed state finds it only while the writer still holds it."""
    return RECORD_STEPS_MARGIN + int(math.ceil(duration_s / step_s))


def host_slices(num_uavs, hosts):
    """(first UAV, UAVs) of each agent host: the swarm split as evenly as it goes, in id order
    (the launcher's and the harness's one rule)."""
    per = -(-num_uavs // hosts)
    return [(first, min(per, num_uavs - first)) for first in range(0, num_uavs, per)]


def plan_host_slices(mission_uavs, plan_uavs, hosts):
    """(host k, first UAV, UAVs) of the hosts with UAVs to fly: the split of the mission's
    whole swarm (host_slices), each host keeping those of its UAVs the plan flies (UAV ids are
    given route by route, so a plan of fewer routes flies the first ids). A host's UAVs thus
    never depend on the plan, and the keystore made for the mission (security.py) grants them."""
    slices = [(k, first, min(count, plan_uavs - first))
              for k, (first, count) in enumerate(host_slices(max(mission_uavs, plan_uavs), hosts))]
    return [s for s in slices if s[2] > 0]


def agent_host_args(common, k, first, count, extra=()):
    """Agent host k's arguments: UAVs first .. first + count - 1 (host_slices)."""
    # a remap of the host node alone: a bare __node:= would rename its agent nodes too
    return common + ["-r", f"{names.AGENT_HOST}:__node:={names.agent_host_name(k)}", "-p", f"first_uav:={first}",
                     "-p", f"num_agents:={count}", *extra]


def clock_args(common, num_uavs, duration_s, schedule, extra=()):
    """The sim clock's arguments."""
    return common + ["-p", f"num_uavs:={num_uavs}", "-p", f"duration_s:={float(duration_s)}",
                     "-p", f"schedule:={schedule}", *extra]
