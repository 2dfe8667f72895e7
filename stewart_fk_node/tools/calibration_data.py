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

"""
A calibration recording read from a bag: measured poses paired with the legs at their stamps.

A tracker runs at its own rate: each measured pose is paired with the leg values linearly
interpolated to its stamp between the two JointStates around it. A pose outside the legs'
recording, or across a gap in it (more than :data:`GAP_FACTOR` times the legs' usual period),
is dropped and counted.
"""

from __future__ import annotations

from typing import Dict, NamedTuple, Sequence

import numpy as np

from ..core.transforms import quaternion_to_rpy

TRUTH_TYPES = ('geometry_msgs/msg/PoseStamped', 'geometry_msgs/msg/PoseWithCovarianceStamped',
               'geometry_msgs/msg/TransformStamped')
JOINT_STATE = 'sensor_msgs/msg/JointState'
GAP_FACTOR = 3.0


class CalibrationError(ValueError):
    """A recording that cannot be calibrated from: the message says why, in one line."""


class Pairs(NamedTuple):
    """
    Measured poses and the leg values at their stamps.

    :ivar stamps_ns: each pose's stamp (ns).
    :ivar poses: (m, 6) roll, pitch, yaw (rad), x, y, z (m) as measured.
    :ivar values: (m, n) the legs' JointState positions at those stamps, in leg order (m).
    :ivar dropped: poses not paired, by reason ('gap', 'outside').
    """

    stamps_ns: np.ndarray
    poses: np.ndarray
    values: np.ndarray
    dropped: Dict[str, int]


def _truth_pose(msg, msgtype: str):
    """Return (stamp ns, (roll, pitch, yaw, x, y, z)) of a measured pose message."""
    stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
    if msgtype.endswith('TransformStamped'):
        p, q = msg.transform.translation, msg.transform.rotation
    else:
        pose = msg.pose.pose if msgtype.endswith('PoseWithCovarianceStamped') else msg.pose
        p, q = pose.position, pose.orientation
    return stamp, (*quaternion_to_rpy(q.x, q.y, q.z, q.w), p.x, p.y, p.z)


def read_recording(bag: str, truth_topic: str, joint_topic: str, joint_names: Sequence[str]):
    """
    Return (joint stamps (k,), joint values (k, n), truth stamps (m,), truth poses (m, 6)).

    :raises CalibrationError: for a bag that cannot be read, a missing topic, a truth topic of
        another type, names that are not ``joint_names`` or non-finite values (naming the
        topic and the stamp).
    """
    try:
        joints, truths = _read(bag, truth_topic, joint_topic, joint_names)
    except CalibrationError:
        raise
    except Exception as exc:  # rosbags' own errors for a missing, truncated or corrupt bag
        raise CalibrationError(f'cannot read bag {bag!r}: {type(exc).__name__}: {exc}') \
            from None
    for topic, rows in ((joint_topic, joints), (truth_topic, truths)):
        bad = next((r for r in rows if not np.all(np.isfinite(r[1]))), None)
        if bad is not None:
            raise CalibrationError(f'{topic}: non-finite values at stamp {bad[0] * 1e-9:.9f} s')
    return (np.array([r[0] for r in joints], dtype=np.int64),
            np.array([r[1] for r in joints], dtype=float).reshape(len(joints), -1),
            np.array([r[0] for r in truths], dtype=np.int64),
            np.array([r[1] for r in truths], dtype=float).reshape(len(truths), 6))


def _read(bag: str, truth_topic: str, joint_topic: str, joint_names: Sequence[str]):
    """Return the (stamp, values) rows of the legs and of the measured poses, in bag order."""
    from pathlib import Path
    from rosbags.highlevel import AnyReader
    joints, truths = [], []
    with AnyReader([Path(bag)]) as reader:
        topics = {c.topic: c for c in reader.connections}
        for topic in (joint_topic, truth_topic):
            if topic not in topics:
                raise CalibrationError(f'bag {bag!r} has no topic {topic} (it has '
                                       f'{", ".join(sorted(topics)) or "none"})')
        if topics[truth_topic].msgtype not in TRUTH_TYPES:
            raise CalibrationError(f'{truth_topic} is {topics[truth_topic].msgtype}, not a '
                                   f'measured pose ({", ".join(TRUTH_TYPES)})')
        wanted = [topics[joint_topic], topics[truth_topic]]
        for connection, _, raw in reader.messages(connections=wanted):
            msg = reader.deserialize(raw, connection.msgtype)
            if connection.topic == joint_topic:
                joints.append(_joint_row(msg, joint_names, joint_topic))
            else:
                truths.append(_truth_pose(msg, connection.msgtype))
    return joints, truths


def _joint_row(msg, joint_names: Sequence[str], topic: str):
    """Return (stamp ns, positions in leg order) of a JointState, matched by name."""
    index = {name: k for k, name in enumerate(msg.name)}
    missing = [name for name in joint_names if name not in index]
    if missing or len(msg.position) != len(msg.name):
        raise CalibrationError(f'{topic}: names {list(msg.name)} do not match joint_names '
                               f'{list(joint_names)}')
    stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
    return stamp, [float(msg.position[index[name]]) for name in joint_names]


def pair(joint_stamps: np.ndarray, joint_values: np.ndarray, truth_stamps: np.ndarray,
         truth_poses: np.ndarray) -> Pairs:
    """Pair each measured pose with the leg values interpolated to its stamp."""
    order = np.argsort(joint_stamps, kind='stable')
    stamps, values = joint_stamps[order], joint_values[order]
    if len(stamps) < 2:
        return Pairs(np.zeros(0, np.int64), np.zeros((0, 6)), np.zeros((0, values.shape[1])),
                     {'outside': len(truth_stamps), 'gap': 0})
    period = float(np.median(np.diff(stamps)))
    after = np.searchsorted(stamps, truth_stamps, side='left')
    inside = (after > 0) & (after < len(stamps)) | (after == 0) & (truth_stamps == stamps[0])
    after = np.clip(after, 1, len(stamps) - 1)
    before = after - 1
    gap = (stamps[after] - stamps[before]) > GAP_FACTOR * period
    keep = inside & ~gap
    span = np.maximum(stamps[after] - stamps[before], 1).astype(float)
    share = ((truth_stamps - stamps[before]) / span)[:, None]
    paired = values[before] + share * (values[after] - values[before])
    return Pairs(truth_stamps[keep], truth_poses[keep], paired[keep],
                 {'outside': int(np.count_nonzero(~inside)),
                  'gap': int(np.count_nonzero(inside & gap))})
