# Copyright 2026 stewart_fk_node developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Write JointState bags from the trajectories (for the benchmarks and the tests)."""

from __future__ import annotations

from typing import Optional, Sequence, Tuple

import numpy as np

from ..core import paper_preset
from ..core.trajectories import sample

JOINT_STATE = 'sensor_msgs/msg/JointState'
DEFAULT_NAMES = tuple(f'leg_{i + 1}' for i in range(6))


def typestore():
    """Return rosbags' Jazzy type store."""
    from rosbags.typesys import get_typestore, Stores
    return get_typestore(Stores.ROS2_JAZZY)


def write_joint_state_bag(path: str, trajectory: str = 'eq23', seconds: float = 2.0,
                          rate: float = 500.0, storage: str = 'sqlite3',
                          names: Sequence[str] = DEFAULT_NAMES, topic: str = '/joint_states',
                          start_ns: int = 1_700_000_000 * 10**9
                          ) -> Tuple[np.ndarray, np.ndarray, Optional[np.ndarray]]:
    """
    Write a rosbag2 bag of JointState displacements at ``rate`` Hz (paper preset).

    :return: (stamps in ns, displacements (m), poses or None).
    """
    from rosbags.rosbag2 import StoragePlugin, Writer
    store = typestore()
    types = store.types
    times = np.arange(0.0, seconds, 1.0 / rate)
    disp, poses = sample(trajectory, paper_preset(), times)
    stamps = start_ns + np.round(times * 1e9).astype(np.int64)
    plugin = {'sqlite3': StoragePlugin.SQLITE3, 'mcap': StoragePlugin.MCAP}[storage]
    writer = Writer(str(path), version=9, storage_plugin=plugin)
    writer.open()
    try:
        conn = writer.add_connection(topic, JOINT_STATE, typestore=store)
        empty = np.zeros(0)
        for stamp, row in zip(stamps.tolist(), disp):
            header = types['std_msgs/msg/Header'](
                types['builtin_interfaces/msg/Time'](stamp // 10**9, stamp % 10**9), '')
            msg = types[JOINT_STATE](header, list(names), np.asarray(row, dtype=np.float64),
                                     empty, empty)
            writer.write(conn, stamp, store.serialize_cdr(msg, JOINT_STATE))
    finally:
        writer.close()
    return stamps, disp, poses


def write_tracker_bag(path: str, true_geometry, seconds: float = 20.0, rate: float = 500.0,
                      tracker_rate: float = 100.0, position_noise_m: float = 2e-5,
                      angle_noise_rad: float = 3.5e-5, trajectory='all_axes',
                      names: Sequence[str] = DEFAULT_NAMES, seed: int = 0,
                      start_ns: int = 1_700_000_000 * 10**9) -> np.ndarray:
    """
    Write a calibration recording: the legs of ``true_geometry`` and a tracker's poses.

    JointState displacements at ``rate`` Hz, and on ``/tracker_pose`` the platform's pose
    (PoseStamped, base frame) at ``tracker_rate`` Hz, stamped between the legs' stamps, with
    normal noise per axis and per angle (roll, pitch, yaw). Return the tracker's true poses.

    :param trajectory: a name of :data:`TRAJECTORIES` defined in pose space, or a function
        of (geometry, times) returning (displacements, poses) as they do.
    """
    from rosbags.rosbag2 import StoragePlugin, Writer
    from ..core.transforms import rpy_to_quaternion
    store = typestore()
    types = store.types
    joint_times = np.arange(0.0, seconds, 1.0 / rate)
    tracker_times = np.arange(0.3 / rate, seconds - 1.0 / rate, 1.0 / tracker_rate)
    motion = trajectory if callable(trajectory) else (
        lambda geometry, times: sample(trajectory, geometry, times))
    disp, _ = motion(true_geometry, joint_times)
    _, truth = motion(true_geometry, tracker_times)
    rng = np.random.default_rng(seed)
    noise = np.concatenate([rng.normal(0.0, angle_noise_rad, (len(truth), 3)),
                            rng.normal(0.0, position_noise_m, (len(truth), 3))], axis=1)
    measured = truth + noise
    writer = Writer(str(path), version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    try:
        joints = writer.add_connection('/joint_states', JOINT_STATE, typestore=store)
        tracker = writer.add_connection('/tracker_pose', 'geometry_msgs/msg/PoseStamped',
                                        typestore=store)
        rows = [(t, joints, row) for t, row in zip(joint_times, disp)]
        rows += [(t, tracker, pose) for t, pose in zip(tracker_times, measured)]
        empty = np.zeros(0)
        for t, connection, row in sorted(rows, key=lambda r: r[0]):
            stamp = start_ns + int(round(t * 1e9))
            header = types['std_msgs/msg/Header'](
                types['builtin_interfaces/msg/Time'](stamp // 10**9, stamp % 10**9), 'base')
            if connection is joints:
                msg = types[JOINT_STATE](header, list(names), np.asarray(row, float), empty,
                                         empty)
            else:
                x, y, z, w = rpy_to_quaternion(*row[:3])
                msg = types['geometry_msgs/msg/PoseStamped'](header, types[
                    'geometry_msgs/msg/Pose'](types['geometry_msgs/msg/Point'](*row[3:]),
                                              types['geometry_msgs/msg/Quaternion'](x, y, z, w)))
            writer.write(connection, stamp, store.serialize_cdr(msg, connection.msgtype))
    finally:
        writer.close()
    return truth
