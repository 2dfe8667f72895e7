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
``~/markers``: the platform as RViz and Foxglove draw it (visualization_msgs/MarkerArray).

Three markers with stable namespaces and ids, so that a viewer updates them in place: the
legs as one LINE_LIST from each B_i to R A_i + Q, and the base and platform outlines as
closed LINE_STRIPs through their joints, all in ``frame_id``.
"""

from __future__ import annotations

import struct
from typing import Sequence

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point
import numpy as np
from rclpy.serialization import serialize_message
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from ..core import Geometry, kernel
from ..cycle.outputs import put_markers

# A viewer redraws at display rate: 30 markers a second look continuous, and at 500 Hz or
# 2 kHz sending one per pose would cost the node and the viewer for nothing seen.
MARKER_PERIOD_S = 1.0 / 30.0
LINE_WIDTH_M = 0.01

_STYLE = {  # namespace: (type, colour r, g, b)
    'legs': (Marker.LINE_LIST, (0.95, 0.6, 0.1)),
    'base': (Marker.LINE_STRIP, (0.5, 0.5, 0.55)),
    'platform': (Marker.LINE_STRIP, (0.2, 0.6, 1.0)),
}


class PlatformMarkers:
    """
    The MarkerArray of a pose as CDR bytes: a template whose moving numbers get written.

    The template is rclpy's serialization of the three markers; :func:`outputs.put_markers`
    (compiled, the node's compiled cycle writes the same way) writes the stamps and R A_i + Q
    at the offsets found here.

    :param geometry: the platform.
    :param frame_id: the base frame, in which every point is given.
    """

    def __init__(self, geometry: Geometry, frame_id: str) -> None:
        self._legs = kernel.leg_table(geometry.platform_points, geometry.base_points,
                                      geometry.home_lengths)
        n = geometry.n_legs
        message = MarkerArray()
        for namespace, (kind, rgb) in _STYLE.items():
            marker = Marker(ns=namespace, id=0, type=kind, action=Marker.ADD)
            marker.header.frame_id = frame_id
            marker.pose.orientation.w = 1.0
            marker.scale.x = LINE_WIDTH_M
            marker.color = ColorRGBA(r=rgb[0], g=rgb[1], b=rgb[2], a=1.0)
            message.markers.append(marker)
        legs, base, platform = message.markers
        # Marks where the moving numbers go: values no geometry has, found in the bytes.
        moving = _SENTINEL + np.arange(3 * (n + 1), dtype=float).reshape(n + 1, 3)
        pairs = np.empty((2 * n, 3))
        pairs[0::2] = geometry.base_points
        pairs[1::2] = moving[:n] + 3 * (n + 1)
        legs.points = _points(pairs)
        base.points = _points(_closed(geometry.base_points))
        platform.points = _points(moving)
        for k, marker in enumerate(message.markers):
            marker.header.stamp = Time(sec=_STAMP_SEC + k, nanosec=_STAMP_NANOSEC)
        raw = serialize_message(message)
        offsets = [_find(raw, struct.pack('<iI', _STAMP_SEC + k, _STAMP_NANOSEC))
                   for k in range(3)]
        offsets.append(_find(raw, struct.pack('<3d', *pairs[1])) - 24)  # B_0 comes first
        offsets.append(_find(raw, struct.pack('<3d', *moving[0])))
        self.template = raw
        self.offsets = np.array(offsets, dtype=np.int64)
        self._buffer = np.frombuffer(raw, dtype=np.uint8).copy()
        self._numbers = np.zeros(3 * (n + 1))

    def update(self, pose: Sequence[float], sec: int, nanosec: int) -> bytes:
        """Return the serialized markers of ``pose`` (rad, m), stamped like its input."""
        put_markers(self._buffer, 0, self.offsets, self._legs,
                    np.ascontiguousarray(pose, dtype=float), sec, nanosec, self._numbers)
        return self._buffer.tobytes()


_SENTINEL = 7.25e5
_STAMP_SEC = 0x7A5A0000
_STAMP_NANOSEC = 0x2B3C4D5E


def _find(raw: bytes, pattern: bytes) -> int:
    at = raw.find(pattern)
    if at < 0 or raw.find(pattern, at + 1) >= 0:
        raise RuntimeError('markers template: a mark is missing or not unique')
    return at


def _closed(points: np.ndarray) -> np.ndarray:
    return np.vstack([points, points[:1]])


def _points(xyz: np.ndarray) -> list:
    return [Point(x=x, y=y, z=z) for x, y, z in xyz.tolist()]
