"""Bags for the tests, written with rosbags from the paper's trajectories (nothing committed)."""

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores
from stewart_fk_node.core import paper_preset
from stewart_fk_node.core.trajectories import sample

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
JOINT_STATE = 'sensor_msgs/msg/JointState'
NAMES = [f'leg_{i + 1}' for i in range(6)]


def joint_state_msg(names, positions, stamp_ns):
    types = TYPESTORE.types
    header = types['std_msgs/msg/Header'](
        types['builtin_interfaces/msg/Time'](stamp_ns // 10**9, stamp_ns % 10**9), '')
    return types[JOINT_STATE](header, list(names), np.asarray(positions, dtype=np.float64),
                              np.zeros(0), np.zeros(0))


def write_bag(path, trajectory='eq23', seconds=2.0, rate=500.0, storage='sqlite3',
              names=NAMES, topic='/joint_states', extra=None, start_ns=1_700_000_000 * 10**9):
    """Write a JointState bag at ``rate``; return (stamps_ns, displacements, poses)."""
    times = np.arange(0.0, seconds, 1.0 / rate)
    disp, poses = sample(trajectory, paper_preset(), times)
    stamps = start_ns + np.round(times * 1e9).astype(np.int64)
    plugin = {'sqlite3': StoragePlugin.SQLITE3, 'mcap': StoragePlugin.MCAP}[storage]
    writer = Writer(str(path), version=9, storage_plugin=plugin)
    writer.open()
    try:
        conn = writer.add_connection(topic, JOINT_STATE, typestore=TYPESTORE)
        for stamp, row in zip(stamps.tolist(), disp):
            msg = joint_state_msg(names, row, stamp)
            writer.write(conn, stamp, TYPESTORE.serialize_cdr(msg, JOINT_STATE))
        if extra:
            extra(writer)
    finally:
        writer.close()
    return stamps, disp, poses


def read_topic(path, topic):
    """Return [(timestamp, message)] of ``topic``."""
    from rosbags.rosbag2 import Reader
    out = []
    with Reader(str(path)) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        for conn, timestamp, raw in reader.messages(connections=conns):
            out.append((timestamp, TYPESTORE.deserialize_cdr(raw, conn.msgtype)))
    return out
