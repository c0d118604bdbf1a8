"""An intruder on a mission's ROS domain, for the DDS Security attack tests (test_security.py).

Run as its own process, in the environment under test (Fast DDS or Cyclone DDS, secure or
not, an enclave of any keystore):
  security_attacker.py --out RESULT.json --uavs N [--forbidden-states 4,5] [--forge]
It subscribes to every topic of the mission graph (sim_clock.topics), with readers that match
any writer, and with --forge publishes, ten times a second, plausible forgeries: states of
every UAV (the topic's id, finite, ticks and epochs in range), a plan with no routes, ticks
and /clock. --forbidden-states: the UAVs whose state writers it tries to create (an enclave
without that permission is refused by its own middleware). It writes RESULT.json once its
entities exist ({"ready": true}) and again when stopped (SIGINT): the messages it received
per topic, the forgeries it sent, the readers and writers refused; a participant refused at start (an
expired certificate) writes {"refused": "..."} and exits 2.
  security_attacker.py --capture PACKETS.bin: every UDP datagram on the loopback (AF_PACKET,
root), length-prefixed, until SIGINT."""
import argparse
import json
import os
import signal
import socket
import struct
import sys
import time

# what marks a forgery, so that a reader tells another intruder's forgeries from the mission's
FORGED_REVISION = 0xF0F0F0
FORGED_CLOCK_S = 1234567890
FORGED_NAME = "forged by an intruder"


def forged_position(uav):
    return 5000.0 + uav, 5000.0, 400.0


def is_forgery(topic, data):
    """Whether serialized `data` on `topic` is one of an intruder's forgeries."""
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock

    from swarm_contracts import names
    from swarm_msgs.msg import MissionPlan, Tick
    from uav_agent.ros_io import state_record
    if topic == names.TICK:
        return deserialize_message(data, Tick).plan_revision == FORGED_REVISION
    if topic == names.CLOCK:
        return deserialize_message(data, Clock).clock.sec == FORGED_CLOCK_S
    if topic == names.PLAN:
        return deserialize_message(data, MissionPlan).mission_name == FORGED_NAME
    if topic.endswith("/state"):
        rec = state_record(data)
        return tuple(rec[3:6]) == forged_position(rec[0])
    return False


def _write(path, doc):
    tmp = path + ".tmp"
    with open(tmp, "w") as handle:
        json.dump(doc, handle)
    os.replace(tmp, path)


def capture(path):
    """UDP payloads seen on lo (IPv4), each as 4-byte length + bytes."""
    sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(0x0003))
    sock.bind(("lo", 0))
    sock.settimeout(0.2)
    stop = []
    signal.signal(signal.SIGINT, lambda *a: stop.append(1))
    signal.signal(signal.SIGTERM, lambda *a: stop.append(1))
    with open(path + ".tmp", "wb") as out:
        open(path + ".ready", "w").close()
        while not stop:
            try:
                frame, (_, _, kind, *_) = sock.recvfrom(65600)
            except TimeoutError:
                continue
            except InterruptedError:
                continue
            if kind == socket.PACKET_OUTGOING:      # each datagram on lo is seen twice
                continue
            if len(frame) < 14 + 20 or frame[12:14] != b"\x08\x00" or frame[14 + 9] != 17:
                continue                            # not IPv4 UDP
            header = (frame[14] & 0x0F) * 4
            payload = frame[14 + header + 8:]
            out.write(struct.pack("<I", len(payload)) + payload)
    os.replace(path + ".tmp", path)


def intrude(args):
    import rclpy
    from builtin_interfaces.msg import Time
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.utilities import get_rmw_implementation_identifier
    from rosgraph_msgs.msg import Clock

    from swarm_contracts import names
    from swarm_contracts.qos import CLOCK_QOS, LATCHED_QOS, TICK_QOS, state_qos
    from swarm_msgs.msg import (
        Checkpoint,
        CheckpointRequest,
        MissionPlan,
        PlannerAnnounce,
        ProcessStatus,
        Rollback,
        Tick,
        TickAck,
        UavLost,
        UavState,
    )
    from uav_agent import state_codec

    received, refused, sent = {}, [], {"states": 0, "plans": 0, "ticks": 0, "clocks": 0}
    try:
        rclpy.init()
        node = rclpy.create_node("intruder")
    except Exception as exc:                    # the participant itself refused
        _write(args.out, {"refused": str(exc).splitlines()[0]})
        return 2
    any_writer = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE)
    latched = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    wanted = [(names.TICK, Tick), (names.CLOCK, Clock), (names.ROLLBACK, Rollback), (names.LOST, UavLost),
              (names.ACK, TickAck), (names.CHECKPOINT_REQUEST, CheckpointRequest), (names.CHECKPOINT, Checkpoint),
              (names.PLAN, MissionPlan), (names.REVISIONS, MissionPlan), (names.ANNOUNCE, PlannerAnnounce),
              (names.PROCESS_STATUS, ProcessStatus)] + [(names.state_topic(u), UavState) for u in range(args.uavs)]

    def count(topic):
        def on_message(data):
            mine = "forged" if is_forgery(topic, data) else "mission"     # another intruder's, or the mission's
            received.setdefault(mine, {})[topic] = received.get(mine, {}).get(topic, 0) + 1
        return on_message
    for topic, msg_type in wanted:
        for qos in (any_writer, latched):
            try:
                node.create_subscription(msg_type, topic, count(topic), qos, raw=True)
            except Exception as exc:           # a reader its permissions do not grant
                refused.append([topic, str(exc).splitlines()[0][:200]])
                break
    def writer(msg_type, topic, qos):
        try:
            return node.create_publisher(msg_type, topic, qos)
        except Exception as exc:               # a writer its permissions do not grant
            refused.append([topic, str(exc).splitlines()[0][:200]])
            return None
    forgers = {}
    if args.forge:
        forgers = dict(plan=writer(MissionPlan, names.PLAN, LATCHED_QOS), tick=writer(Tick, names.TICK, TICK_QOS),
                       clock=writer(Clock, names.CLOCK, CLOCK_QOS),
                       states=[writer(UavState, names.state_topic(u), state_qos(16)) for u in range(args.uavs)])
    for uav in args.forbidden_states:
        writer(UavState, names.state_topic(uav), state_qos(16))
    _write(args.out, {"ready": True})
    stop = []
    signal.signal(signal.SIGINT, lambda *a: stop.append(1))
    signal.signal(signal.SIGTERM, lambda *a: stop.append(1))
    n, next_forgery = 0, time.monotonic()
    while not stop:
        rclpy.spin_once(node, timeout_sec=0.05)
        if not forgers or time.monotonic() < next_forgery:
            continue
        next_forgery += 0.1                    # ten rounds of forgeries a second
        n += 1
        tick, epoch = 1 + (n * 7) % 2000, n % 40       # plausible: in the mission's range
        for uav, pub in enumerate(forgers["states"]):
            if pub is None:
                continue
            pub.publish(state_codec.write(uav, tick, epoch, state_codec.stamp_ns(tick, 0.5), *forged_position(uav),
                                          30.0, 0.0, 0.0, 0.0, 0.0, 30.0, 0, 1, 0, _ids(), _carried()))
            sent["states"] += 1
        for key, forgery in (("ticks", Tick(tick=tick, epoch=epoch, step_s=0.5, mode=Tick.MODE_SYNC, window=1,
                                            plan_revision=FORGED_REVISION)),
                             ("clocks", Clock(clock=Time(sec=FORGED_CLOCK_S))),
                             ("plans", MissionPlan(mission_name=FORGED_NAME))):
            pub = forgers[key.rstrip("s")]
            if pub is not None:
                pub.publish(forgery)
                sent[key] += 1
    _write(args.out, {"ready": True, "received": received, "sent": sent, "refused": refused,
                      "rmw": get_rmw_implementation_identifier()})
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


def _ids():
    import numpy as np
    return np.zeros(0, dtype=int)


def _carried():
    import numpy as np
    return np.zeros((0, 3))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="the result file (JSON)")
    parser.add_argument("--uavs", type=int, default=0)
    parser.add_argument("--forbidden-states", type=lambda s: [int(u) for u in s.split(",") if u], default=[])
    parser.add_argument("--forge", action="store_true")
    parser.add_argument("--capture", help="capture the loopback's UDP payloads into this file instead")
    from rclpy.utilities import remove_ros_args
    args = parser.parse_args(remove_ros_args(sys.argv if argv is None else ["attacker", *argv])[1:])
    if args.capture:
        capture(args.capture)
        return 0
    return intrude(args)


if __name__ == "__main__":
    sys.exit(main())
