"""Start ROS 2 node executables as OS processes and stop them by PID.

Used by the mission launcher and by the system tests: every node runs as its own process,
exactly the file `ros2 run <pkg> <exe>` would start, with its output in a log file."""
import contextlib
import ctypes
import fcntl
import os
import random
import shutil
import signal
import subprocess
import tempfile
import time

DOMAINS = range(30, 100)         # ROS_DOMAIN_IDs for isolated graphs (0-29 left to the user's own)
LEASE_DIR = os.path.join(tempfile.gettempdir(), "swarm_ros_domains")
_leases = {}                    # domain -> the open lock file that holds it for this process


def lease_domain(wanted=None, among=DOMAINS) -> int:
    """A ROS_DOMAIN_ID no other isolated graph on this machine holds (or `wanted`, if free),
    held by this process until release_domain() or its exit: an flock on LEASE_DIR/<id>.lock,
    which the kernel drops when the process dies, even by SIGKILL. Drawn at random so that
    graphs started at once try different domains first. Two missions or test sessions at once
    would otherwise draw the same domain now and then and see each other's nodes. A drawn
    domain must also have no DDS participant on this network (domains_in_use): a graph the lock
    does not cover (a process left running after its lease, another /tmp, a user's own nodes)
    would otherwise feed its states to ours. `wanted` is the caller's choice and is only locked;
    `among`: the domains drawn from (all of DOMAINS)."""
    os.makedirs(LEASE_DIR, exist_ok=True)
    busy = set() if wanted is not None else domains_in_use()
    for domain in [wanted] if wanted is not None else random.sample(list(among), len(among)):
        if domain in busy:
            continue
        handle = open(os.path.join(LEASE_DIR, f"{domain}.lock"), "a")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:         # held by a live graph, maybe one of this process's own
            handle.close()
            continue
        _leases[domain] = handle
        return domain
    if wanted is not None:
        raise RuntimeError(f"ROS_DOMAIN_ID {wanted} is held by another running graph ({LEASE_DIR}/{wanted}.lock)")
    raise RuntimeError(f"every ROS_DOMAIN_ID {DOMAINS.start}-{DOMAINS.stop - 1} is held by a running graph "
                       f"(lock files in {LEASE_DIR}) or has DDS participants on this network ({len(busy)}); "
                       f"stop one, or end the processes holding them (`fuser {LEASE_DIR}/*`)")


RTPS_PORT_BASE, RTPS_DOMAIN_GAIN = 7400, 250    # the RTPS port mapping (Fast DDS and Cyclone DDS defaults)


def domains_in_use() -> set:
    """Domains of DOMAINS with a UDP socket bound to one of their RTPS ports (PB + DG * domain
    and the next DG - 1) on this network namespace, whichever process or container it is in:
    a live DDS participant (its discovery and user ports). /proc/net/udp lists them all."""
    busy = set()
    for table in ("/proc/net/udp", "/proc/net/udp6"):
        try:
            with open(table) as handle:
                rows = handle.read().splitlines()[1:]
        except OSError:
            continue
        for row in rows:
            port = int(row.split()[1].rsplit(":", 1)[1], 16)
            domain = (port - RTPS_PORT_BASE) // RTPS_DOMAIN_GAIN
            if port >= RTPS_PORT_BASE and domain in DOMAINS:
                busy.add(domain)
    return busy


def release_domain(env_or_domain):
    """Give back a domain from lease_domain() (or an isolated_ros_env's), once its graph is stopped."""
    domain = env_or_domain["ROS_DOMAIN_ID"] if isinstance(env_or_domain, dict) else env_or_domain
    handle = _leases.pop(int(domain), None)
    if handle is not None:
        handle.close()                  # closing the only descriptor drops the flock


def isolated_ros_env(domain_id=None, base=None):
    """Environment for an isolated ROS graph: its own domain (leased, unless given), discovery on loopback."""
    env = dict(base if base is not None else os.environ)
    env["ROS_DOMAIN_ID"] = str(domain_id if domain_id is not None else lease_domain())
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.pop("ROS_LOCALHOST_ONLY", None)
    env["PYTHONUNBUFFERED"] = "1"
    env.setdefault("RCUTILS_COLORIZED_OUTPUT", "0")
    return env


def processes_with(key: str, value: str) -> dict:
    """pid -> command line of every live process (not this one, nor a zombie) whose environment
    holds key=value: the processes a test session started, which inherit its marker."""
    tag = f"{key}={value}".encode()
    out = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit() or int(entry) == os.getpid():
            continue
        try:
            with open(f"/proc/{entry}/environ", "rb") as handle:
                if tag not in handle.read().split(b"\0"):
                    continue
            with open(f"/proc/{entry}/cmdline", "rb") as handle:
                out[int(entry)] = handle.read().replace(b"\0", b" ").decode(errors="replace").strip()
        except OSError:         # gone meanwhile, or not ours to read
            continue
    return {pid: cmd for pid, cmd in out.items() if cmd}      # a zombie has no command line


def shared_memory_mapped(pid) -> set:
    """The /dev/shm files (Fast DDS segments among them) process `pid` maps; empty if it is gone."""
    try:
        with open(f"/proc/{pid}/maps") as handle:
            return {line.split("/dev/shm/", 1)[1].strip() for line in handle if "/dev/shm/" in line}
    except OSError:
        return set()


CRASH_SAFE_PROFILE = os.path.join("config", "fastdds", "crash_safe.xml")   # under the project root


def crash_safe_env(env, root="."):
    """`env` for processes that may be SIGKILLed: Fast DDS over UDP on loopback, no shared
    memory, whose locks a killed process could leave held (config/fastdds/crash_safe.xml says
    why). SYSTEM_DEFAULT: with LOCALHOST rmw_fastrtps would add shared memory back."""
    env = dict(env)
    env["FASTRTPS_DEFAULT_PROFILES_FILE"] = os.path.abspath(os.path.join(root, CRASH_SAFE_PROFILE))
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "SYSTEM_DEFAULT"
    env.pop("FASTDDS_BUILTIN_TRANSPORTS", None)
    return env


MIDDLEWARES = ("fastdds", "cyclonedds")
SHIM = os.path.join("lib", "rmw_shim", "librmw_fastrtps_cpp.so")     # tools/build_cyclonedds.sh


class MiddlewareError(RuntimeError):
    pass


def _cyclonedds_shim():
    """The directory of the shim that switches the PyPI wheels to Cyclone DDS, or None where
    the ament prefixes hold a real rmw_cyclonedds_cpp that RMW_IMPLEMENTATION selects."""
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    for prefix in prefixes:
        if os.path.isfile(os.path.join(prefix, SHIM)):
            return os.path.dirname(os.path.join(prefix, SHIM))
    for prefix in prefixes:
        if os.path.isfile(os.path.join(prefix, "lib", "librmw_cyclonedds_cpp.so")):
            return None
    raise MiddlewareError("rmw_cyclonedds_cpp is not installed: run `make setup` (it builds it, with Debian's "
                          "cyclonedds-dev), or install ros-jazzy-rmw-cyclonedds-cpp on a ROS 2 system")


MIDDLEWARE_MARK = "_SWARM_MIDDLEWARE"    # in a process's environment once it runs on its middleware


def _wanted(middleware, keystore):
    return f"{middleware}{':' + os.path.abspath(keystore) if keystore else ''}"


def runs_on(middleware, keystore=None) -> bool:
    """Whether this process already runs on `middleware` (with `keystore`): rclpy loads its
    middleware when the process starts, so a program that wants another one starts again."""
    return os.environ.get(MIDDLEWARE_MARK, "fastdds") == _wanted(middleware, keystore)


def run_again_on(middleware, argv, keystore=None):
    """This program (`sys.executable *argv`) started again in this process on `middleware`
    (with `keystore`); MiddlewareError when it is not installed. Does not return."""
    env = middleware_env(os.environ, middleware, keystore)
    env[MIDDLEWARE_MARK] = _wanted(middleware, keystore)
    import sys
    sys.stdout.flush()
    sys.stderr.flush()
    os.execve(sys.executable, [sys.executable, *argv], env)


def default_middleware():
    """(middleware, why): Cyclone DDS where it is installed (faster here, and the one that
    carries DDS Security: benchmarks/RESULTS.md, issue 41), else the wheels' Fast DDS, with the
    one line that says why."""
    try:
        _cyclonedds_shim()
    except MiddlewareError as exc:
        return "fastdds", f"Cyclone DDS not available ({exc}): using Fast DDS"
    return "cyclonedds", ""


def middleware_env(env, middleware="fastdds", keystore=None):
    """`env` for processes on `middleware` (MIDDLEWARES); with `keystore` (Cyclone DDS only),
    DDS Security enforced with that keystore (each process then needs `--enclave /NAME`).
    Cyclone DDS with the PyPI wheels: their librcl links librmw_fastrtps_cpp.so by name, so
    the shim directory goes first on LD_LIBRARY_PATH and the wheels' bootstrap, which would
    reorder the path, is marked done (the path set here holds everything it adds)."""
    if middleware not in MIDDLEWARES:
        raise MiddlewareError(f"unknown middleware {middleware!r}: expected one of {', '.join(MIDDLEWARES)}")
    if keystore is not None and middleware != "cyclonedds":
        raise MiddlewareError("DDS Security needs Cyclone DDS (the wheels' Fast DDS is built without it)")
    env = dict(env)
    for key in ("ROS_SECURITY_ENABLE", "ROS_SECURITY_STRATEGY", "ROS_SECURITY_KEYSTORE"):
        env.pop(key, None)
    if middleware == "fastdds":
        return env
    shim = _cyclonedds_shim()
    env["RMW_IMPLEMENTATION"] = "rmw_cyclonedds_cpp"
    env.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)
    if shim is not None:
        import glob
        import sys
        wheels = [os.path.join(sys.prefix, "lib")] + sorted(glob.glob(os.path.join(
            sys.prefix, "lib", f"python{sys.version_info.major}.{sys.version_info.minor}", "site-packages",
            "ros_*.libs")))
        path = [shim] + wheels + [p for p in env.get("LD_LIBRARY_PATH", "").split(os.pathsep) if p]
        env["LD_LIBRARY_PATH"] = os.pathsep.join(dict.fromkeys(path))
        env["_ROS_WHEELS_BOOTSTRAP_COMPLETE"] = "1"
    if keystore is not None:
        env.update(ROS_SECURITY_ENABLE="true", ROS_SECURITY_STRATEGY="Enforce",
                   ROS_SECURITY_KEYSTORE=os.path.abspath(keystore))
    return env


def enclave_args(env, name):
    """The ROS arguments that put a process in enclave /name, when `env` enables security."""
    return ["--enclave", f"/{name}"] if env.get("ROS_SECURITY_ENABLE") == "true" else []


@contextlib.contextmanager
def in_ros_env(env):
    """Run this process's own rclpy in `env`'s ROS domain, with its discovery and Fast DDS
    settings (and restore the environment)."""
    keys = ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_STATIC_PEERS", "FASTDDS_BUILTIN_TRANSPORTS",
            "FASTRTPS_DEFAULT_PROFILES_FILE")
    saved = {k: os.environ.get(k) for k in keys}
    for k in keys:
        if k in env:
            os.environ[k] = env[k]
        else:
            os.environ.pop(k, None)
    try:
        yield env
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def executable(package, name):
    """Path of an installed node executable: <prefix>/lib/<package>/<name>."""
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        path = os.path.join(prefix, "lib", package, name)
        if os.path.isfile(path) and os.access(path, os.X_OK):
            return path
    found = shutil.which(name)
    if found:
        return found
    raise FileNotFoundError(f"executable {package}/{name} not found under AMENT_PREFIX_PATH; "
                            "run `make setup` and source install/setup.bash")


def _die_with_parent():
    """In the child before exec: SIGTERM it when the process that started it dies, so that a
    launcher killed outright (SIGKILL, a test's timeout) leaves no node running."""
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(1, signal.SIGTERM)           # PR_SET_PDEATHSIG
    except OSError:
        pass


class NodeProcess:
    """One node executable as a child process, output to `log_path`."""

    def __init__(self, package, name, args=(), env=None, log_path=None, cwd=None, wrapper=()):
        """wrapper: a command that runs the node, e.g. ("ip", "netns", "exec", "ns1")."""
        self.label = f"{package}/{name}"
        self.log_path = log_path or f"/tmp/{package}_{name}_{os.getpid()}.log"
        os.makedirs(os.path.dirname(os.path.abspath(self.log_path)), exist_ok=True)
        self._log = open(self.log_path, "wb")
        self.proc = subprocess.Popen([*wrapper, executable(package, name), *args], env=env, cwd=cwd,
                                     stdout=self._log, stderr=subprocess.STDOUT,
                                     start_new_session=True, preexec_fn=_die_with_parent)

    @property
    def pid(self):
        return self.proc.pid

    def alive(self):
        return self.proc.poll() is None

    def log_text(self):
        if not self._log.closed:
            self._log.flush()
        with open(self.log_path, "rb") as handle:
            return handle.read().decode(errors="replace")

    def stop(self, timeout=5.0):
        """SIGINT, then SIGTERM, then SIGKILL, each to the process group of this PID."""
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            if not self.alive():
                break
            try:
                os.killpg(self.proc.pid, sig)
            except ProcessLookupError:
                break
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                continue
        self.proc.wait()
        self._log.close()
        return self.proc.returncode

    def kill(self):
        """SIGKILL right away (fault injection)."""
        if self.alive():
            os.killpg(self.proc.pid, signal.SIGKILL)
        self.proc.wait()


def wait_ready(env, processes: dict, timeout: float) -> dict:
    """Wait until every process of `processes` (node name -> NodeProcess) has said it is ready
    (swarm_contracts.status READY on /process_status), from a node of this process on env's
    ROS domain, in a context of its own; node name -> its ready detail. TimeoutError naming
    the one that did not, with the end of its log (at once if it exited)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from swarm_contracts.status import READY, StatusBoard
    with in_ros_env(env):
        context = rclpy.Context()
        rclpy.init(context=context)
        try:
            node = rclpy.create_node("ready_watch", context=context)
            executor = SingleThreadedExecutor(context=context)
            executor.add_node(node)
            board = StatusBoard(node)
            deadline = time.monotonic() + timeout
            said = {name: board.wait_for(name, READY, max(0.0, deadline - time.monotonic()), proc=proc,
                                         spin=executor.spin_once) for name, proc in processes.items()}
            executor.shutdown()
            node.destroy_node()
            return said
        finally:
            rclpy.try_shutdown(context=context)
