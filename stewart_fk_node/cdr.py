"""
Little-endian CDR for the two message types the replay tool writes, with struct.

rosbags' generic serializer takes ~18 us for a PoseStamped and ~25 us for a DiagnosticArray
here, more than the solve; these fixed layouts take a few us. Tests hold the bytes equal to
rosbags' for many messages.
"""

from __future__ import annotations

import struct
from typing import Optional, Sequence, Tuple

_ENCAPSULATION = b'\x00\x01\x00\x00'  # CDR_LE
_U32 = struct.Struct('<I')
_TIME = struct.Struct('<iI')
_POSE = struct.Struct('<7d')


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


def _align(offset: int, size: int) -> int:
    return offset + (-(offset - 4) % size)


def _read_string(buf: memoryview, offset: int) -> Tuple[str, int]:
    offset = _align(offset, 4)
    (size,) = _U32.unpack_from(buf, offset)
    offset += 4
    if size == 0 or offset + size > len(buf):
        raise ValueError('CDR string runs past the end of the message')
    return bytes(buf[offset:offset + size - 1]).decode(), offset + size


def _read_doubles(buf: memoryview, offset: int) -> Tuple[list, int]:
    offset = _align(offset, 4)
    (count,) = _U32.unpack_from(buf, offset)
    offset += 4
    if count:
        offset = _align(offset, 8)
    end = offset + 8 * count
    if end > len(buf):
        raise ValueError('CDR sequence runs past the end of the message')
    return list(struct.unpack_from(f'<{count}d', buf, offset)), end


def joint_state(raw: bytes) -> Optional[Tuple[int, int, list, list, list]]:
    """
    Decode sensor_msgs/msg/JointState: (sec, nanosec, names, positions, velocities).

    Returns None for a big-endian message (let rosbags decode it).

    :raises ValueError: for a truncated or malformed message.
    """
    buf = memoryview(raw)
    if len(buf) < 12:
        raise ValueError('CDR message too short for a JointState')
    if buf[1] != 1:
        return None
    try:
        sec, nanosec = _TIME.unpack_from(buf, 4)
        _, offset = _read_string(buf, 12)  # frame_id
        offset = _align(offset, 4)
        (count,) = _U32.unpack_from(buf, offset)
        offset += 4
        names = []
        for _ in range(count):
            name, offset = _read_string(buf, offset)
            names.append(name)
        positions, offset = _read_doubles(buf, offset)
        velocities, offset = _read_doubles(buf, offset)
    except struct.error as exc:
        raise ValueError(f'CDR message truncated ({exc})') from None
    return sec, nanosec, names, positions, velocities
