"""UavState in its CDR wire form, written and read without building Python message objects.

An agent publishes one state per step and reads every state of up to 13 neighbours; with
rclpy's generated classes (13 nested NeighbourInfo objects per message) that conversion cost
more than the whole simulation step. Agents therefore publish the serialized bytes and take
their neighbours' states raw, reading only the fields the model needs. The layout is fixed
by swarm_msgs/msg/UavState.msg with frame_id "map"; `read` refuses any other layout (it
returns None and the caller falls back to rclpy's deserializer), and test_state_codec.py
checks both directions against rclpy's own (de)serialisation.
"""
import math
import struct

import numpy as np

from sim_clock import protocol

ENCAPSULATION = b"\x00\x01\x00\x00"           # CDR, little-endian
FRAME = b"map\x00"
# Body offsets (alignment is relative to the body, after the 4-byte encapsulation).
_HEAD = struct.Struct("<iII4sI4xQQ3d3d3dIIB3xI")
NEIGHBOUR = np.dtype([("uav_id", "<u4"), ("pad", "<u4"), ("position", "<f8", 3)])
HEAD_SIZE = _HEAD.size                      # 128 bytes; the neighbours start 8-aligned
_TICK = struct.Struct("<QQ")                # tick, epoch at body offset 24
_POSITION = struct.Struct("<3d")            # at body offset 40
_UAV_ID = struct.Struct("<I")               # at body offset 16
_COUNT = struct.Struct("<I")                # neighbour count at body offset 124


def write(uav_id, tick, epoch, stamp_ns, x, y, z, vx, vy, vz, heading, climb, speed,
          subswarm_id, waypoint_index, mode, nb_ids, carried_pos) -> bytes:
    count = len(nb_ids)
    sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
    head = _HEAD.pack(sec, nanosec, 4, FRAME, uav_id, tick, epoch, x, y, z, vx, vy, vz,
                      heading, climb, speed, subswarm_id, waypoint_index, mode, count)
    nbs = np.zeros(count, dtype=NEIGHBOUR)
    nbs["uav_id"] = nb_ids
    nbs["position"] = carried_pos
    return ENCAPSULATION + head + nbs.tobytes()


def read_tick(data: bytes):
    """(tick, epoch) of a serialized UavState, or None if its layout is not ours."""
    if len(data) < 4 + HEAD_SIZE or data[12:20] != b"\x04\x00\x00\x00" + FRAME:
        return None
    return _TICK.unpack_from(data, 4 + 24)


MAX_NEIGHBOURS = 13      # neighbours of a UAV (table 3.1), the one home: model.py takes it from here
_CARRIED = [struct.Struct("<" + "I4x3d" * k) for k in range(MAX_NEIGHBOURS + 1)]   # id, pad, x, y, z


def defect(data: bytes, uav: int, num_uavs: int):
    """Why a serialized UavState of our layout cannot be UAV `uav`'s state in a swarm of
    num_uavs, or None: another UAV's id, a position or carried position that is not a finite
    number (a sum of coordinates beyond 1e308 counts as such), more than 13 carried
    neighbours, a carried id outside the swarm, a short message. Only what the model reads
    (position, carried neighbours) and the id are checked; plain struct reads, since every
    state an agent receives passes here (about 2 us)."""
    if _UAV_ID.unpack_from(data, 4 + 16)[0] != uav:
        return "uav_id is not the topic's"
    if not math.isfinite(sum(_POSITION.unpack_from(data, 4 + 40))):
        return "position not finite"
    count = _COUNT.unpack_from(data, 4 + 124)[0]
    if count > MAX_NEIGHBOURS:
        return "more than 13 neighbours"
    if len(data) < 4 + HEAD_SIZE + count * NEIGHBOUR.itemsize:
        return "truncated"
    if count:
        values = _CARRIED[count].unpack_from(data, 4 + HEAD_SIZE)
        if max(values[0::4]) >= num_uavs or not math.isfinite(sum(values) - sum(values[0::4])):
            return "carried neighbour not in the swarm or not finite"
    return None


def read_neighbour_view(data: bytes):
    """(position (x, y, z), carried ids (k,), carried positions (k, 3)) of our layout."""
    position = _POSITION.unpack_from(data, 4 + 40)
    count = struct.unpack_from("<I", data, 4 + 124)[0]
    nbs = np.frombuffer(data, dtype=NEIGHBOUR, count=count, offset=4 + HEAD_SIZE)
    return position, nbs["uav_id"].astype(np.int64), nbs["position"].copy()


def read_record(data: bytes):
    """(uav_id, tick, epoch, x, y, z, heading, subswarm_id, waypoint_index, mode) of our
    layout, or None for any other (then use rclpy's deserializer)."""
    if read_tick(data) is None:
        return None
    f = _HEAD.unpack_from(data, 4)
    return (f[4], f[5], f[6], f[7], f[8], f[9], f[13], f[16], f[17], f[18])


stamp_ns = protocol.stamp_ns     # the tick-to-stamp rule is the clock protocol's
