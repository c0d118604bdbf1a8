"""play: republish a mission bag on its original topics, with its original timing.

  play BAG [--rate R] [--loop] [--delay S] [--ack-timeout S]

Every topic of the bag (/clock included, so nodes with use_sim_time follow the replay) is
published with the QoS its recorder saw offered, message bytes unchanged; the gaps between
messages are the recorded ones divided by --rate. Before it exits the player waits (at most
--ack-timeout seconds) until every reliable reader has acknowledged every message: a reader
that lags would otherwise lose the last messages of a topic, which nothing after them reveals
as missing. Acknowledged is not taken: a reader with a KEEP_LAST queue that falls further
behind a fast replay still loses the oldest ones (the recorder keeps 5000 messages a topic,
100,000 of /swarm/ack, every UAV's acks on one topic). A bag whose recorder was killed is
reindexed first. A reader that lags so far that a writer's history stays full slows the
replay down (each message is retried, for at most --ack-timeout)."""
import argparse
import sys
import time

from rclpy.duration import Duration
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from swarm_contracts.exits import EXIT_BAD_INPUT, EXIT_OK

from .bag import BagError, message_class, open_reader


def rclpy_qos(conn) -> QoSProfile:
    offered = conn.ext.offered_qos_profiles
    if not offered:
        return QoSProfile(depth=100)
    q = offered[0]
    reliability = (ReliabilityPolicy.BEST_EFFORT if q.reliability.name == "BEST_EFFORT"
                   else ReliabilityPolicy.RELIABLE)
    durability = (DurabilityPolicy.TRANSIENT_LOCAL if q.durability.name == "TRANSIENT_LOCAL"
                  else DurabilityPolicy.VOLATILE)
    # KEEP_ALL: at --rate > 1 a reader may lag; a reliable writer then waits for it instead
    # of overwriting samples it has not delivered
    return QoSProfile(depth=max(int(q.depth), 1), history=HistoryPolicy.KEEP_ALL,
                      reliability=reliability, durability=durability)


def wait_for_readers(publishers, timeout_s) -> list:
    """Wait until every reliable reader has acknowledged every message (one deadline for all
    topics); the topics that still have unacknowledged messages."""
    deadline = time.monotonic() + timeout_s
    return [topic for topic, publisher in publishers.items()
            if not publisher.wait_for_all_acked(Duration(seconds=max(0.0, deadline - time.monotonic())))]


class ReaderStalled(RuntimeError):
    """A reader acknowledged nothing for --ack-timeout: the replay cannot go on."""


def publish(publisher, topic, data, timeout_s):
    """Publish, waiting while a reader that lags keeps the writer's KEEP_ALL history full (the
    middleware gives up after its own short blocking time): a slow reader slows the replay down
    instead of ending it."""
    deadline = None                     # from the first refusal on
    while True:
        try:
            publisher.publish(data)
            return
        except rclpy_implementation.RCLError as exc:
            deadline = deadline or time.monotonic() + timeout_s
            if time.monotonic() > deadline:
                raise ReaderStalled(f"{topic}: a reader has acknowledged nothing for {timeout_s:g} s "
                               f"(--ack-timeout), the message cannot be published: {exc}") from None
            time.sleep(0.01)


def play(bag, rate=1.0, loop=False, delay=1.0, ack_timeout=30.0, log=print):
    import rclpy
    reader = open_reader(bag)
    rclpy.init()
    node = rclpy.create_node("bag_player")
    try:
        publishers = {}
        for conn in reader.connections:
            if conn.topic not in publishers:
                publishers[conn.topic] = node.create_publisher(message_class(conn.msgtype), conn.topic,
                                                               rclpy_qos(conn))
        log(f"play: {bag}: {sum(c.msgcount for c in reader.connections)} messages on "
            f"{len(publishers)} topics at rate {rate:g}")
        end = time.monotonic() + delay                   # let subscribers discover the topics
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        count = 0
        while True:
            first = None
            start = time.monotonic()
            for conn, stamp, data in reader.messages():
                if first is None:
                    first = stamp
                due = start + (stamp - first) / 1e9 / rate
                wait = due - time.monotonic()
                if wait > 0:
                    time.sleep(wait)
                publish(publishers[conn.topic], conn.topic, data, ack_timeout)
                count += 1
            if not loop:
                break
        log(f"play: {count} messages published")
        unacknowledged = wait_for_readers(publishers, ack_timeout)
        if unacknowledged:
            log(f"play: warning: after {ack_timeout:g} s {len(unacknowledged)} topics still have messages a "
                f"reader has not acknowledged: {', '.join(unacknowledged)}")
        end = time.monotonic() + delay                   # acknowledged is not yet taken: let readers drain
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        return count
    finally:
        reader.close()
        node.destroy_node()
        rclpy.try_shutdown()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bag")
    parser.add_argument("--rate", type=float, default=1.0)
    parser.add_argument("--loop", action="store_true")
    parser.add_argument("--delay", type=float, default=1.0,
                        help="seconds to wait for subscribers before playing, and for readers to take the last messages")
    parser.add_argument("--ack-timeout", type=float, default=30.0,
                        help="at most this many seconds to wait, after the last message, for reliable readers to "
                             "acknowledge every message")
    args = parser.parse_args(argv)
    for name in ("rate", "ack_timeout"):
        if getattr(args, name) <= 0:
            print(f"play: error: --{name.replace('_', '-')} must be positive", file=sys.stderr)
            return EXIT_BAD_INPUT
    try:
        play(args.bag, args.rate, args.loop, args.delay, args.ack_timeout)
    except (BagError, ReaderStalled) as exc:
        print(f"play: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        pass
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
