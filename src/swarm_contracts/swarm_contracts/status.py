"""The contract by which a mission's processes tell the launcher (and test harnesses) what they
have done: swarm_msgs/ProcessStatus on /process_status, one writer (StatusWriter) and one
reader (StatusBoard), so that no process's log text is ever parsed for control; and how
every node's main starts (node_or_exit) and ends (spin_until_shutdown)."""
import json
import os
import sys
import time

from rclpy.duration import Duration

from swarm_msgs.msg import ProcessStatus

from . import names
from .exits import EXIT_BAD_INPUT, EXIT_OK
from .qos import EVENT_QOS
from .timeouts import STATUS_DELIVERY_S

STATUS_TOPIC = names.PROCESS_STATUS
EXITED_GRACE_S = 3.0        # a process gone: what it said last may still wait in this reader's queue
# the events, as swarm_msgs/ProcessStatus names them (test_contracts checks every one)
READY = ProcessStatus.EVENT_READY                       # every node, once it serves: its figures
BAG_CLOSED = ProcessStatus.EVENT_BAG_CLOSED             # the recorder
SIMULATION_ENDED = ProcessStatus.EVENT_SIMULATION_ENDED  # the sim clock: its run summary
HOST_DONE = ProcessStatus.EVENT_HOST_DONE               # an agent host at the end of its flight
ABORTING = ProcessStatus.EVENT_ABORTING                 # the launcher: it stops the mission before its end


def node_or_exit(label, make, errors=(), args=None, own_signals=False):
    """rclpy.init(args) and the node make() builds; on bad parameters or input (one of
    `errors`, or rclpy's parameter errors) one line `label: error: ...` on stderr and exit
    EXIT_BAD_INPUT, never a traceback; interrupted while starting, exit EXIT_OK quietly.
    own_signals: rclpy installs no signal handlers (the node handles SIGINT and SIGTERM itself,
    between its callbacks: the recorder, which must not be interrupted inside a bag write).
    Every node's main starts so."""
    import rclpy
    from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
    from rclpy.executors import ExternalShutdownException
    from rclpy.signals import SignalHandlerOptions
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO if own_signals else SignalHandlerOptions.ALL)
    try:
        return make()
    except (*errors, InvalidParameterTypeException, InvalidParameterValueException) as exc:
        print(f"{label}: error: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        sys.exit(EXIT_BAD_INPUT)
    except (KeyboardInterrupt, ExternalShutdownException):
        rclpy.try_shutdown()
        sys.exit(EXIT_OK)


def spin_until_shutdown(node, spin, before_destroy=None):
    """spin() until it returns, Ctrl-C or an external shutdown; then before_destroy() (if
    given), the node destroyed and rclpy shut down. Every node's main ends so."""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    try:
        spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if before_destroy is not None:
            before_destroy()
        node.destroy_node()
        rclpy.try_shutdown()


class StatusWriter:
    def __init__(self, node):
        self.node = node
        self.publisher = node.create_publisher(ProcessStatus, STATUS_TOPIC, EVENT_QOS)

    def send(self, event: str, deliver_s: float = 0.0, **detail):
        """Publish `event` with its figures (and the sender's pid); deliver_s > 0 (a process
        about to exit: its writer goes with it) waits that long at most until a reader has
        matched (a run of a second or two can end before discovery has matched the launcher's
        reader, which then gets the event from this writer's history) and every matched reader
        has acknowledged it."""
        detail.setdefault("pid", os.getpid())
        self.publisher.publish(ProcessStatus(node=self.node.get_name(), event=event, detail=json.dumps(detail)))
        if deliver_s <= 0:
            return
        deadline = time.monotonic() + deliver_s
        while self.publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.01)
        self.publisher.wait_for_all_acked(Duration(seconds=max(0.0, deadline - time.monotonic())))

    def send_last(self, event: str, readers_matched_only=False, **detail):
        """send() for a process about to exit: delivered, or STATUS_DELIVERY_S given up;
        readers_matched_only: to the readers matched now (none: sent, not waited for)."""
        waits = not readers_matched_only or self.publisher.get_subscription_count() > 0
        self.send(event, deliver_s=STATUS_DELIVERY_S if waits else 0.0, **detail)


class StatusBoard:
    """What the processes said: the latest detail of every (node, event)."""

    def __init__(self, node):
        self.node = node
        self.events = {}
        self.subscription = node.create_subscription(ProcessStatus, STATUS_TOPIC, self._on_status, EVENT_QOS)

    def _on_status(self, msg):
        self.events[(msg.node, msg.event)] = json.loads(msg.detail)

    def get(self, node: str, event: str):
        """The detail dict of `node`'s `event`, or None if it has not said so (yet)."""
        return self.events.get((node, event))

    def of_event(self, event: str) -> dict:
        """node -> detail of every node that sent `event`."""
        return {n: d for (n, e), d in self.events.items() if e == event}

    def wait_for(self, node: str, event: str, timeout: float, proc=None, spin=None, pid=None) -> dict:
        """Spin (spin(timeout_sec), default rclpy.spin_once of the board's node) until `node`
        has said `event`; its detail. TimeoutError after `timeout` s, or at once when `proc`
        (a swarm_processes.NodeProcess) has exited without saying it, with the end of its log.
        With `pid`, only that process's event counts (every event carries its pid): a
        restarted node's predecessor may still be heard late."""
        if spin is None:
            import rclpy
            spin = lambda timeout_sec: rclpy.spin_once(self.node, timeout_sec=timeout_sec)  # noqa: E731
        deadline = time.monotonic() + timeout
        exited = None
        said = lambda: (d := self.get(node, event)) is not None and (  # noqa: E731
            pid is None or d.get("pid") == pid)
        while not said():
            if proc is not None and exited is None and not proc.alive():
                exited = time.monotonic()             # it may have said so just before it exited:
            if exited is not None and time.monotonic() - exited > EXITED_GRACE_S:   # what it sent is still queued
                raise TimeoutError(f"{node} exited ({proc.proc.returncode}) before '{event}': "
                                   f"{proc.log_text()[-3000:]}")
            if time.monotonic() > deadline:
                log = f": {proc.log_text()[-3000:]}" if proc is not None else ""
                raise TimeoutError(f"{node} did not say '{event}' within {timeout:.0f} s{log}")
            spin(timeout_sec=0.1)
        return self.get(node, event)
