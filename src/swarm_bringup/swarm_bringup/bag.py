"""rosbag2 bags with MCAP storage, through rosbags: the type store (ROS 2 Jazzy plus the
swarm_msgs definitions from the install tree, so every schema is embedded and Foxglove decodes
our messages), QoS conversion, message classes by type name, and `reindex` for a bag whose
recorder was killed (the MCAP file then ends after its last complete chunk and has no
footer, and rosbag2's metadata.yaml was never written)."""
import glob
import importlib
import os
import shutil
import struct

from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.rosbag2.storage_mcap import McapReader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from swarm_contracts.exits import EXIT_BAD_INPUT, EXIT_OK

MCAP_MAGIC = b"\x89MCAP0\r\n"
OP_CHUNK, OP_DATA_END, OP_FOOTER = 0x06, 0x0F, 0x02


class BagError(RuntimeError):
    pass


MESSAGE_PACKAGES = ("swarm_msgs", "foxglove_msgs")


def swarm_typestore():
    """Jazzy's types plus this workspace's messages, swarm_msgs and foxglove_msgs (read from
    the installed .msg files)."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for package in MESSAGE_PACKAGES:
        for path in sorted(glob.glob(os.path.join(_share_dir(package), "msg", "*.msg"))):
            name = os.path.splitext(os.path.basename(path))[0]
            with open(path) as handle:
                types.update(get_types_from_msg(handle.read(), f"{package}/msg/{name}"))
    store.register(types)
    return store


def _share_dir(package):
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        path = os.path.join(prefix, "share", package)
        if os.path.isdir(path):
            return path
    raise BagError(f"package {package} not found under AMENT_PREFIX_PATH (source install/setup.bash)")


def message_class(type_name: str):
    """The rclpy message class of 'pkg/msg/Type'."""
    package, kind, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)


def bag_qos(profile) -> Qos:
    """A rosbags Qos from an rclpy QoSProfile (what the publisher offered)."""
    zero = QosTime(0, 0)
    return Qos(QosHistory.KEEP_LAST, int(profile.depth or 1),
               QosReliability(int(profile.reliability)), QosDurability(int(profile.durability)),
               zero, zero, QosLiveliness.AUTOMATIC, zero, False)


def open_writer(path):
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    return writer


def write_fast(writer, connection, timestamp, data):
    """Writer.write without its check that the connection is registered (a scan comparing
    the NamedTuples of every connection: most of the recorder's time with 90 topics). The
    bookkeeping close() needs is kept."""
    writer.storage.write(connection, timestamp, data)
    writer.counts[connection.id] += 1
    if timestamp < writer.min_timestamp:
        writer.min_timestamp = timestamp
    if timestamp > writer.max_timestamp:
        writer.max_timestamp = timestamp


def flush_chunk(writer):
    """Close the pending MCAP chunk and push it to disk, so that a recorder killed at any
    moment loses at most what arrived since (rosbags closes chunks only at 1 MiB)."""
    storage = writer.storage
    if storage is not None and storage.chunk.bio.tell():
        storage.close_chunk()
        storage.bio.flush()
        os.fsync(storage.bio.fileno())


def mcap_files(bag_dir):
    files = sorted(glob.glob(os.path.join(bag_dir, "*.mcap")))
    if not files:
        raise BagError(f"{bag_dir}: no .mcap file; not a rosbag2 bag with MCAP storage")
    return files


def needs_reindex(bag_dir) -> bool:
    if not os.path.exists(os.path.join(bag_dir, "metadata.yaml")):
        return True
    for path in mcap_files(bag_dir):
        with open(path, "rb") as handle:
            handle.seek(0, os.SEEK_END)
            if handle.tell() < 37:
                return True
            handle.seek(-8, os.SEEK_END)
            if handle.read(8) != MCAP_MAGIC:
                return True
    return False


def _complete_prefix(path) -> int:
    """Byte offset after the last complete chunk (and its message indexes)."""
    with open(path, "rb") as handle:
        data = handle.read()
    if not data.startswith(MCAP_MAGIC):
        raise BagError(f"{path}: not an MCAP file")
    offset = len(MCAP_MAGIC)
    good, have_chunk = None, False
    while offset + 9 <= len(data):
        op = data[offset]
        (length,) = struct.unpack_from("<Q", data, offset + 1)
        end = offset + 9 + length
        if end > len(data) or op in (OP_DATA_END, OP_FOOTER):
            break                       # the record the kill cut short, or the summary
        have_chunk |= op == OP_CHUNK
        good = end
        offset = end
    if not have_chunk:
        raise BagError(f"{path}: no complete chunk was written; nothing to recover")
    return good


def reindex(bag_dir) -> dict:
    """Make a bag whose recorder died readable again: keep every complete chunk of its MCAP
    file, close the file (data end + footer), and rewrite it through rosbags' writer so the
    bag has its summary and metadata.yaml. Returns counts per topic."""
    if not needs_reindex(bag_dir):
        return {}
    store = swarm_typestore()
    recovered = {}
    for path in mcap_files(bag_dir):
        keep = _complete_prefix(path)
        with open(path, "r+b") as handle:
            handle.truncate(keep)
            handle.seek(keep)
            handle.write(struct.pack("<BQI", OP_DATA_END, 4, 0))
            handle.write(struct.pack("<BQQQI", OP_FOOTER, 20, 0, 0, 0) + MCAP_MAGIC)
        reader = McapReader(_path(path))
        reader.open()
        tmp_dir = bag_dir.rstrip("/") + ".reindex"
        shutil.rmtree(tmp_dir, ignore_errors=True)
        writer = Writer(tmp_dir, version=9, storage_plugin=StoragePlugin.MCAP)
        writer.open()
        conns = {}
        for conn in reader.connections:
            conns[conn.topic] = writer.add_connection(
                conn.topic, conn.msgtype, msgdef=conn.msgdef.data, rihs01=conn.digest or None,
                typestore=store, offered_qos_profiles=conn.ext.offered_qos_profiles)
        reader.close()
        # the messages in the file's order: the recorder writes sim-time stamps, which a
        # rollback or a marker tick sets back, and rosbags reads an unindexed file only in order
        from mcap.reader import NonSeekingReader
        with open(path, "rb") as handle:
            for _, channel, message in NonSeekingReader(handle).iter_messages():
                writer.write(conns[channel.topic], message.log_time, message.data)
                recovered[channel.topic] = recovered.get(channel.topic, 0) + 1
        writer.close()
        written = mcap_files(tmp_dir)[0]
        os.replace(written, path)
        with open(os.path.join(tmp_dir, "metadata.yaml")) as handle:
            meta = handle.read().replace(os.path.basename(written), os.path.basename(path))
        with open(os.path.join(bag_dir, "metadata.yaml"), "w") as handle:
            handle.write(meta)
        shutil.rmtree(tmp_dir, ignore_errors=True)
    return recovered


def _path(path):
    from pathlib import Path
    return Path(path)


def open_reader(bag_dir):
    """A rosbags Reader of the bag, reindexing it first if its recorder was killed."""
    if not os.path.isdir(bag_dir):
        raise BagError(f"{bag_dir}: no such bag directory")
    reindex(bag_dir)
    reader = Reader(bag_dir)
    reader.open()
    return reader


def main(argv=None):
    """reindex BAG: close a bag whose recorder was killed (like `ros2 bag reindex`)."""
    import argparse
    import sys
    parser = argparse.ArgumentParser(description=main.__doc__.splitlines()[0])
    parser.add_argument("bag")
    args = parser.parse_args(argv)
    try:
        if not needs_reindex(args.bag):
            print(f"reindex: {args.bag} is complete; nothing to do")
            return EXIT_OK
        counts = reindex(args.bag)
    except BagError as exc:
        print(f"reindex: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(f"reindex: {args.bag}: recovered {sum(counts.values())} messages on {len(counts)} topics")
    return EXIT_OK


if __name__ == "__main__":
    raise SystemExit(main())
