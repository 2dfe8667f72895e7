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
What the node makes of an input the compiled cycle did not read, and the clock it stamps by.

:func:`decode_joint_state` is the general way's decoding (this package's reader, rclpy's
for what it does not read); :class:`InputClock` keeps ``input.stamp``'s rules against the
node's ROS clock: the receipt time, the driver's stamping as it changes, and a driver's
clock far from the node's.
"""

from __future__ import annotations

import time
from typing import Optional, Tuple

from rclpy.node import Node
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState

from ..pipeline.stamps import InputStamps
from ..wire import cdr

# (sec, nanosec, names, positions, velocities) of one JointState
Decoded = Tuple[int, int, list, object, list]


def decode_joint_state(reader: cdr.JointStateReader, raw: bytes
                       ) -> Tuple[Optional[Decoded], str]:
    """
    Return (the message's fields, '') or (None, why it cannot be decoded).

    The reader takes little-endian CDR; rclpy decodes what it does not (big-endian CDR) and
    refuses what Fast CDR refuses: then nothing is solved or published.
    """
    try:
        decoded = reader.read(raw)
        if decoded is not None:
            return decoded, ''
        problem = 'not little-endian CDR'
    except ValueError as exc:
        problem = str(exc)
    try:
        msg = deserialize_message(raw, JointState)
    except RuntimeError as exc:  # rmw's RMWError: Fast CDR refused the bytes
        return None, f'undecodable JointState ({problem}; {type(exc).__name__})'
    return (msg.header.stamp.sec, msg.header.stamp.nanosec, list(msg.name),
            list(msg.position), list(msg.velocity)), ''


class InputClock:
    """
    The stamps of a node's outputs (``input.stamp``) on its ROS clock.

    Without ``use_sim_time`` the ROS clock is the system's (CLOCK_REALTIME), which the
    compiled cycle reads itself; under /clock the node hands the time in (rclpy's
    ``Clock.now()`` costs more than a warm cycle, so only then).

    :param node: the node whose clock, parameter and logger serve.
    :param stamps: the node's ``input.stamp`` rules.
    :ivar receipt_from_ros: whether the node hands the compiled cycle the time of arrival.
    """

    def __init__(self, node: Node, stamps: InputStamps) -> None:
        self._node = node
        self.stamps = stamps
        self.now_ns = time.time_ns
        self.receipt_from_ros = False
        self.follow_sim_time()

    def _ros_now_ns(self) -> int:
        return self._node.get_clock().now().nanoseconds

    def follow_sim_time(self) -> None:
        """Read the clock as rclpy does: /clock with ``use_sim_time``, else the system's."""
        sim_time = self._node.get_parameter('use_sim_time').value
        self.now_ns = self._ros_now_ns if sim_time else time.time_ns
        self.receipt_from_ros = sim_time and self.stamps.mode != 'header'

    def receipt_ns(self, raw: bytes) -> int:
        """Return the ROS clock for an input stamped on arrival under /clock, else -1."""
        return self._ros_now_ns() if self.receipt_from_ros and self.stamps.by_node(raw) \
            else -1

    def follow_stamping(self, by_node: bool) -> None:
        """Say so when inputs become stamped on arrival, or by the driver again."""
        if by_node != self.stamps.last_by_node:
            note = self.stamps.note(bool(by_node))
            if note:
                self._node.get_logger().info(note)

    def check_age(self, header_ns: int, clock_ns: int) -> None:
        """Warn once when a driver's header stamp is far from the node's clock."""
        warning = self.stamps.age_warning(header_ns, clock_ns)
        if warning:
            self._node.get_logger().warning(warning)
