"""The contract by which a mission's processes tell the launcher (and test harnesses) what they
have done: swarm_msgs/ProcessStatus on /process_status, one writer (StatusWriter) and one
reader (StatusBoard), so that no process's log text is ever parsed for control; and the exit
statuses every executable of the mission uses."""
import json
import sys
import time

from rclpy.duration import Duration

from swarm_msgs.msg import ProcessStatus

from . import topics
from .qos import EVENT_QOS

# Exit statuses of every executable of the mission (the nodes, the launcher)
EXIT_OK = 0
EXIT_FAILED = 1                 # the launcher: a node failed (its log is printed)
EXIT_BAD_INPUT = 2              # a node: bad parameters or input, refused with a message naming it
EXIT_INCOMPLETE = 3             # the launcher: the mission flew, its result is INCOMPLETE
EXIT_INTERRUPTED = 130          # the launcher: Ctrl-C or SIGTERM, every process stopped

STATUS_TOPIC = topics.PROCESS_STATUS
STATUS_DELIVERY_S = 5.0      # a process about to exit waits this long at most for its readers


def node_or_exit(label, make, errors=(), args=None):
    """rclpy.init(args) and the node make() builds; on bad parameters or input (one of
    `errors`, or rclpy's parameter errors) one line `label: error: ...` on stderr and exit
    EXIT_BAD_INPUT, never a traceback; interrupted while starting, exit EXIT_OK quietly.
    Every node's main starts so."""
    import rclpy
    from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
    from rclpy.executors import ExternalShutdownException
    rclpy.init(args=args)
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
        """Publish `event` with its figures; deliver_s > 0 (a process about to exit: its writer
        goes with it) waits that long at most until a reader has matched (a run of a second or
        two can end before discovery has matched the launcher's reader, which then gets the
        event from this writer's history) and every matched reader has acknowledged it."""
        self.publisher.publish(ProcessStatus(node=self.node.get_name(), event=event, detail=json.dumps(detail)))
        if deliver_s <= 0:
            return
        deadline = time.monotonic() + deliver_s
        while self.publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.01)
        self.publisher.wait_for_all_acked(Duration(seconds=max(0.0, deadline - time.monotonic())))


class StatusBoard:
    """What the processes said: the latest detail of every (node, event)."""

    def __init__(self, node):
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
