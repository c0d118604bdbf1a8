"""The hand-written UavState wire form equals rclpy's serialisation, both ways."""
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from swarm_msgs.msg import NeighbourInfo, UavState
from uav_agent import state_codec as codec


def message(count, rng):
    msg = UavState()
    msg.header.frame_id = "map"
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 500_000_000
    msg.uav_id, msg.tick, msg.epoch = 7, 25, 3
    msg.position.x, msg.position.y, msg.position.z = rng.normal(size=3) * 1000
    msg.velocity.x, msg.velocity.y, msg.velocity.z = rng.normal(size=3)
    msg.heading, msg.climb_angle, msg.speed = 0.3, -0.01, 29.5
    msg.subswarm_id, msg.waypoint_index, msg.mode = 2, 4, UavState.MODE_TURN_SYNC
    for _ in range(count):
        info = NeighbourInfo(uav_id=int(rng.integers(0, 1000)))
        info.position.x, info.position.y, info.position.z = rng.normal(size=3) * 100
        msg.neighbours.append(info)
    return msg


@pytest.mark.parametrize("count", [0, 1, 5, 13])
def test_write_equals_rclpy_serialisation(count):
    msg = message(count, np.random.default_rng(count))
    ids = [n.uav_id for n in msg.neighbours]
    pos = [(n.position.x, n.position.y, n.position.z) for n in msg.neighbours]
    data = codec.write(msg.uav_id, msg.tick, msg.epoch, 12_500_000_000, msg.position.x,
                       msg.position.y, msg.position.z, msg.velocity.x, msg.velocity.y,
                       msg.velocity.z, msg.heading, msg.climb_angle, msg.speed, msg.subswarm_id,
                       msg.waypoint_index, msg.mode, ids, np.array(pos).reshape(count, 3))
    assert deserialize_message(data, UavState) == msg
    assert without_padding(data, count) == without_padding(serialize_message(msg), count)


def without_padding(data, count):
    """The bytes with CDR alignment padding zeroed (rclpy leaves whatever was in memory)."""
    pads = [(20, 24), (121, 124)] + [(128 + 32 * k + 4, 128 + 32 * k + 8) for k in range(count)]
    out = bytearray(data)
    for start, end in pads:
        out[4 + start: 4 + end] = bytes(end - start)
    return bytes(out)


@pytest.mark.parametrize("count", [0, 13])
def test_read_takes_the_fields_of_rclpy_bytes(count):
    msg = message(count, np.random.default_rng(10 + count))
    data = serialize_message(msg)
    assert codec.read_tick(data) == (25, 3)
    position, ids, pos = codec.read_neighbour_view(data)
    assert position == (msg.position.x, msg.position.y, msg.position.z)
    assert ids.tolist() == [n.uav_id for n in msg.neighbours]
    assert np.array_equal(pos, np.array([(n.position.x, n.position.y, n.position.z)
                                         for n in msg.neighbours]).reshape(count, 3))


def test_other_layouts_are_refused():
    msg = message(2, np.random.default_rng(0))
    msg.header.frame_id = "odom"
    assert codec.read_tick(serialize_message(msg)) is None
    assert codec.read_tick(b"\x00\x01\x00\x00") is None


@pytest.mark.parametrize("change, why", [
    (dict(), None),
    (dict(uav_id=8), "uav_id is not the topic's"),
    (dict(x=float("nan")), "position not finite"),
    (dict(z=float("-inf")), "position not finite"),
    (dict(ids=[1000]), "carried neighbour not in the swarm or not finite"),
    (dict(carried=[(0.0, float("inf"), 0.0)]), "carried neighbour not in the swarm or not finite"),
])
def test_defect_names_what_makes_a_state_bogus_in_both_layouts(change, why):
    from uav_agent.ros_io import message_defect
    fields = dict(uav_id=7, x=1.0, y=2.0, z=3.0, ids=[4], carried=[(5.0, 6.0, 7.0)])
    fields.update(change)
    data = codec.write(fields["uav_id"], 25, 3, 0, fields["x"], fields["y"], fields["z"], 0.0, 0.0, 0.0,
                       0.0, 0.0, 30.0, 1, 2, 0, fields["ids"], np.array(fields["carried"]))
    assert codec.defect(data, 7, 1000) == why
    assert message_defect(deserialize_message(data, UavState), 7, 1000) == why


def test_defect_refuses_more_than_13_neighbours_and_short_messages():
    data = codec.write(7, 25, 3, 0, 1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 30.0, 1, 2, 0,
                       list(range(14)), np.zeros((14, 3)))
    assert codec.defect(data, 7, 1000) == "more than 13 neighbours"
    data = codec.write(7, 25, 3, 0, 1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 30.0, 1, 2, 0, [1, 2], np.zeros((2, 3)))
    assert codec.defect(data[:-8], 7, 1000) == "truncated"
