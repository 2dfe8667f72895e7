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
Little-endian CDR of the node's hot path and the replay tool's messages, with struct.

rosbags' generic serializer costs more per message than the solve itself for a PoseStamped
or a DiagnosticArray; these fixed layouts cost a fraction of it. The node's raw subscription
and serialized pose publishing skip rclpy's message objects likewise (see
:class:`JointStateReader`). Tests hold the bytes equal to rosbags' and rclpy's.
"""

from __future__ import annotations

import struct
from typing import NamedTuple, Optional, Sequence, Tuple

import numpy as np

_ENCAPSULATION = b'\x00\x01\x00\x00'  # CDR_LE
_U32 = struct.Struct('<I')
_TIME = struct.Struct('<iI')
_TIME_LENGTH = struct.Struct('<iII')  # stamp, then the frame_id's length
_POSE = struct.Struct('<7d')
_COVARIANCE = struct.Struct('<36d')
_TWIST = struct.Struct('<6d')


def _string(out: bytearray, text: str) -> None:
    """Append a CDR string: uint32 length with the NUL, bytes, NUL; 4-byte aligned."""
    pad = -(len(out) - 4) % 4  # alignment counts from after the encapsulation header
    if pad:
        out += b'\x00' * pad
    data = text.encode()
    out += _U32.pack(len(data) + 1)
    out += data
    out += b'\x00'


def _header(out: bytearray, sec: int, nanosec: int, frame_id: str) -> None:
    out += _TIME.pack(sec, nanosec)
    _string(out, frame_id)


def pose_stamped(sec: int, nanosec: int, frame_id: str,
                 pose: Tuple[float, float, float, float, float, float, float]) -> bytes:
    """
    Serialize geometry_msgs/msg/PoseStamped.

    :param pose: x, y, z (m), then the quaternion x, y, z, w.
    """
    out = bytearray(_ENCAPSULATION)
    _header(out, sec, nanosec, frame_id)
    pad = -(len(out) - 4) % 8  # doubles align to 8
    if pad:
        out += b'\x00' * pad
    out += _POSE.pack(*pose)
    return bytes(out)


def diagnostic_array(sec: int, nanosec: int, frame_id: str, level: int, name: str,
                     message: str, hardware_id: str,
                     values: Sequence[Tuple[str, str]]) -> bytes:
    """Serialize a diagnostic_msgs/msg/DiagnosticArray holding one DiagnosticStatus."""
    out = bytearray(_ENCAPSULATION)
    _header(out, sec, nanosec, frame_id)
    pad = -(len(out) - 4) % 4
    if pad:
        out += b'\x00' * pad
    out += _U32.pack(1)  # one status
    out.append(level)    # byte level
    _string(out, name)
    _string(out, message)
    _string(out, hardware_id)
    pad = -(len(out) - 4) % 4
    if pad:
        out += b'\x00' * pad
    out += _U32.pack(len(values))
    for key, value in values:
        _string(out, key)
        _string(out, value)
    return bytes(out)


def _doubles(out: bytearray, values: Sequence[float]) -> None:
    """Append a CDR float64 sequence: 4-aligned uint32 count, then 8-aligned doubles."""
    pad = -(len(out) - 4) % 4
    if pad:
        out += b'\x00' * pad
    out += _U32.pack(len(values))
    if values:
        pad = -(len(out) - 4) % 8
        if pad:
            out += b'\x00' * pad
        out += struct.pack(f'<{len(values)}d', *values)


def joint_state(sec: int, nanosec: int, frame_id: str, names: Sequence[str],
                positions: Sequence[float], velocities: Sequence[float] = (),
                efforts: Sequence[float] = ()) -> bytes:
    """Serialize sensor_msgs/msg/JointState (SI units as the message: m or rad, m/s or rad/s)."""
    out = bytearray(_ENCAPSULATION)
    _header(out, sec, nanosec, frame_id)
    pad = -(len(out) - 4) % 4
    if pad:
        out += b'\x00' * pad
    out += _U32.pack(len(names))
    for name in names:
        _string(out, name)
    for values in (positions, velocities, efforts):
        _doubles(out, values)
    return bytes(out)


def stamp(raw: bytes) -> Tuple[int, int]:
    """Return (sec, nanosec) of a serialized message that starts with a std_msgs/Header."""
    return _TIME.unpack_from(raw, 4)


def _align(offset: int, size: int) -> int:
    return offset + (-(offset - 4) % size)


def _read_string(buf: memoryview, offset: int) -> Tuple[str, int]:
    offset = _align(offset, 4)
    (size,) = _U32.unpack_from(buf, offset)
    offset += 4
    if size == 0 or offset + size > len(buf):
        raise ValueError('CDR string runs past the end of the message')
    if buf[offset + size - 1] != 0:
        raise ValueError('CDR string without its terminating NUL')
    return bytes(buf[offset:offset + size - 1]).decode(), offset + size


def _doubles_span(buf: memoryview, offset: int) -> Tuple[int, int, int]:
    """Return (count, start, end) of the float64 sequence at ``offset``."""
    offset = _align(offset, 4)
    (count,) = _U32.unpack_from(buf, offset)
    offset += 4
    if count:
        offset = _align(offset, 8)
    end = offset + 8 * count
    if end > len(buf):
        raise ValueError('CDR sequence runs past the end of the message')
    return count, offset, end


class NamesLayout(NamedTuple):
    """
    Where the names of a JointState stream lie (:attr:`JointStateReader.names_layout`).

    :ivar offset: where the names sequence starts, from the message's first byte.
    :ivar raw: its bytes, from the sequence's count to the last name's NUL.
    :ivar names: the names they decode to.
    """

    offset: int
    raw: bytes
    names: list


class JointStateReader:
    """
    Decode the sensor_msgs/msg/JointState messages of one stream.

    A driver sends the same names in every message: while the bytes of the names repeat at
    the same offset, :meth:`read` returns the names decoded before (the same list object; do
    not modify it) instead of decoding them again. Decoding the same bytes from the same
    offset gives the same names, so the cache cannot change a result.
    """

    def __init__(self) -> None:
        self._names_offset = -1
        self._names_bytes = b''
        self._names: list = []
        self._names_end = -1
        self._positions = np.zeros(0, dtype='<f8')
        self._position_bytes = memoryview(self._positions).cast('B')
        # The layout after the names while they repeat: positions' count, the doubles
        # skipped, velocities' count in one unpack (see _layout).
        self._counts = struct.Struct('<I')
        self._start = self._end = 0

    def read(self, raw: bytes) -> Optional[Tuple[int, int, list, np.ndarray, list]]:
        """
        Return (sec, nanosec, names, positions, velocities) of one serialized message.

        ``positions`` is a float64 array the reader owns and overwrites in its next read
        (copy it to keep it): the solver takes it as it is. Returns None when the message is
        not little-endian CDR (decode it with a generic deserializer).

        :raises ValueError: for a truncated or malformed message.
        """
        # One function, few calls: at 500 Hz the caches are cold for every message, and each
        # Python call then costs microseconds.
        size = len(raw)
        if size < 17:
            raise ValueError('CDR message too short for a JointState')
        if raw[0] != 0 or raw[1] != 1:
            return None
        try:
            sec, nanosec, frame_size = _TIME_LENGTH.unpack_from(raw, 4)
            if frame_size == 0:
                raise ValueError('CDR string without its terminating NUL')
            offset = 16 + frame_size
            offset += -(offset - 4) % 4
            same = offset == self._names_offset and raw.startswith(self._names_bytes, offset)
            if same:
                try:
                    count, velocity_count = self._counts.unpack_from(raw, self._names_end)
                except struct.error:
                    count = -1
                same = count == self._positions.size  # else another layout: decode in full
            if same:
                names = self._names
                start, end = self._start, self._end
            else:
                names, start, end = self._layout(raw, offset)
                (velocity_count,) = _U32.unpack_from(raw, end)
            self._position_bytes[:] = raw[start:end]
            offset = end + 4
            if velocity_count:
                offset += -(offset - 4) % 8
                stop = offset + 8 * velocity_count
                if stop > size:
                    raise ValueError('CDR sequence runs past the end of the message')
                velocities = list(struct.unpack_from(f'<{velocity_count}d', raw, offset))
                offset = stop + (-(stop - 4) % 4)
            else:
                velocities = []
            # effort: unused, but a message cut inside it is malformed all the same
            (count,) = _U32.unpack_from(raw, offset)
            if count and offset + 4 + (-offset % 8) + 8 * count > size:
                raise ValueError('CDR sequence runs past the end of the message')
        except struct.error as exc:
            raise ValueError(f'CDR message truncated ({exc})') from None
        except UnicodeDecodeError:
            raise ValueError('CDR string is not UTF-8') from None
        return sec, nanosec, names, self._positions, velocities

    @property
    def names_layout(self) -> Optional[NamesLayout]:
        """Return the layout of the names sequence last decoded, None before one."""
        if self._names_offset < 0:
            return None
        return NamesLayout(self._names_offset, self._names_bytes, self._names)

    def _layout(self, raw: bytes, offset: int) -> Tuple[list, int, int]:
        """Decode the names at ``offset``; cache them and the positions' layout after them."""
        start = offset
        (count,) = _U32.unpack_from(raw, offset)
        offset += 4
        names = []
        for _ in range(count):
            name, offset = _read_string(raw, offset)
            names.append(name)
        names_end = offset
        count, first, end = _doubles_span(raw, offset)
        if count != self._positions.size:
            self._positions = np.zeros(count, dtype='<f8')  # little-endian, as the CDR
            self._position_bytes = memoryview(self._positions).cast('B')
        self._names_end, self._start, self._end = names_end, first, end
        # positions' count (4-aligned after the names), skip to the end of the doubles, then
        # velocities' count: the end is 4-aligned as the doubles are 8-aligned.
        gap = (first - names_end) - (-(names_end - 4) % 4) - 4
        self._counts = struct.Struct(f'<{-(names_end - 4) % 4}xI{gap + 8 * count}xI')
        # Cached last: a message cut in its positions leaves no half-made cache behind.
        self._names_offset, self._names_bytes, self._names = start, raw[start:names_end], names
        return names, first, end


class PoseStampedWriter:
    """Serialize geometry_msgs/msg/PoseStamped of one frame_id into a reused buffer."""

    def __init__(self, frame_id: str) -> None:
        self.template = pose_stamped(0, 0, frame_id, (0.0,) * 7)
        self._buffer = bytearray(self.template)
        self.data_offset = len(self.template) - _POSE.size  # where x, y, z, qx ... qw go

    def write(self, sec: int, nanosec: int, x: float, y: float, z: float, qx: float,
              qy: float, qz: float, qw: float) -> bytes:
        """Return the serialized message: the position (m), then the quaternion x, y, z, w."""
        buffer = self._buffer
        _TIME.pack_into(buffer, 4, sec, nanosec)
        _POSE.pack_into(buffer, self.data_offset, x, y, z, qx, qy, qz, qw)
        return bytes(buffer)


def tf_message(sec: int, nanosec: int, frame_id: str, child_frame_id: str,
               transform: Tuple[float, float, float, float, float, float, float]) -> bytes:
    """
    Serialize a tf2_msgs/msg/TFMessage holding one geometry_msgs/msg/TransformStamped.

    :param transform: the translation x, y, z (m), then the rotation quaternion x, y, z, w.
    """
    out = bytearray(_ENCAPSULATION)
    out += _U32.pack(1)  # one transform
    _header(out, sec, nanosec, frame_id)
    _string(out, child_frame_id)
    pad = -(len(out) - 4) % 8
    if pad:
        out += b'\x00' * pad
    out += _POSE.pack(*transform)
    return bytes(out)


class TFMessageWriter:
    """Serialize the TFMessage frame_id -> child_frame_id of one pose into a reused buffer."""

    def __init__(self, frame_id: str, child_frame_id: str) -> None:
        self.template = tf_message(0, 0, frame_id, child_frame_id, (0.0,) * 7)
        self._buffer = bytearray(self.template)
        self._transform_at = self.data_offset = len(self._buffer) - _POSE.size

    def write(self, sec: int, nanosec: int, x: float, y: float, z: float, qx: float,
              qy: float, qz: float, qw: float) -> bytes:
        """Return the serialized message: the translation (m), then the rotation x, y, z, w."""
        buffer = self._buffer
        _TIME.pack_into(buffer, 8, sec, nanosec)  # after the encapsulation and the count
        _POSE.pack_into(buffer, self._transform_at, x, y, z, qx, qy, qz, qw)
        return bytes(buffer)


class PoseWithCovarianceWriter:
    """Serialize geometry_msgs/msg/PoseWithCovarianceStamped of one frame_id, reused buffer."""

    def __init__(self, frame_id: str) -> None:
        out = bytearray(pose_stamped(0, 0, frame_id, (0.0,) * 7))
        out += _COVARIANCE.pack(*([0.0] * 36))  # the pose's doubles end 8-aligned
        self._buffer = out
        self.template = bytes(out)
        self._pose_at = self.data_offset = len(out) - _COVARIANCE.size - _POSE.size

    def write(self, sec: int, nanosec: int, pose7: Sequence[float],
              covariance: Sequence[float]) -> bytes:
        """Return the message: x, y, z (m), the quaternion x, y, z, w, 36 covariances."""
        buffer = self._buffer
        _TIME.pack_into(buffer, 4, sec, nanosec)
        _POSE.pack_into(buffer, self._pose_at, *pose7)
        _COVARIANCE.pack_into(buffer, self._pose_at + _POSE.size, *covariance)
        return bytes(buffer)


class TwistStampedWriter:
    """Serialize geometry_msgs/msg/TwistStamped of one frame_id into a reused buffer."""

    def __init__(self, frame_id: str) -> None:
        out = bytearray(_ENCAPSULATION)
        _header(out, 0, 0, frame_id)
        pad = -(len(out) - 4) % 8
        if pad:
            out += b'\x00' * pad
        self._twist_at = self.data_offset = len(out)
        out += _TWIST.pack(*([0.0] * 6))
        self._buffer = out
        self.template = bytes(out)

    def write(self, sec: int, nanosec: int, linear: Sequence[float],
              angular: Sequence[float]) -> bytes:
        """Return the message: linear (m/s), then angular (rad/s) velocity, x, y, z each."""
        buffer = self._buffer
        _TIME.pack_into(buffer, 4, sec, nanosec)
        _TWIST.pack_into(buffer, self._twist_at, *linear, *angular)
        return bytes(buffer)


class JointStateWriter:
    """
    Serialize sensor_msgs/msg/JointState of fixed names into a reused buffer.

    A driver's messages differ only in stamp and positions: those bytes are written into a
    template, the rest is serialized once (a few us per message instead of rclpy's message
    construction and conversion, ~tens of us).
    """

    def __init__(self, names: Sequence[str], frame_id: str = '') -> None:
        self._count = len(names)
        self._buffer = bytearray(joint_state(0, 0, frame_id, names, (0.0,) * self._count))
        # positions sit before the empty velocity and effort sequences (two uint32 counts)
        self.position_offset = len(self._buffer) - 8 - 8 * self._count
        self._positions = struct.Struct(f'<{self._count}d')

    def write(self, sec: int, nanosec: int, positions: Sequence[float]) -> bytes:
        """Return the serialized message; ``positions`` holds one value per name."""
        if len(positions) != self._count:
            raise ValueError(f'positions: {len(positions)} values for {self._count} names')
        buffer = self._buffer
        _TIME.pack_into(buffer, 4, sec, nanosec)
        self._positions.pack_into(buffer, self.position_offset, *positions)
        return bytes(buffer)
