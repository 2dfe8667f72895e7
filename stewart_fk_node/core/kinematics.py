"""
Inverse kinematics, eq. (3), and the Jacobian of F, eq. (8).

Two forms of the same formulas:

- numpy functions that take any number of poses at once (``poses`` of shape (..., 6)): used for
  the Jacobian, training data, batch checks and anything not on the per-cycle hot path;
- :class:`Residual`, the per-cycle F(P) = f(P) - L_M of eq. (4) in plain Python floats. For six
  legs numpy's per-call overhead (about 1 us a call) costs more than the arithmetic, so the hot
  path does the ~150 float operations directly (measured ~2 us vs ~7 us for the numpy form).
  Tests hold the two forms to each other.
"""

from __future__ import annotations

from math import cos, sin, sqrt
from typing import List, Sequence, Tuple

import numpy as np

from .geometry import Geometry

_INF = float('inf')


def rotation_matrix(rpy: np.ndarray) -> np.ndarray:
    """
    R = Rz(yaw) Ry(pitch) Rx(roll), eq. (2): platform {U} axes in base {L} axes.

    :param rpy: (..., 3) roll, pitch, yaw in rad.
    :return: (..., 3, 3) rotation matrices.
    """
    rpy = np.asarray(rpy, dtype=float)
    c = np.cos(rpy)
    s = np.sin(rpy)
    c1, c2, c3 = c[..., 0], c[..., 1], c[..., 2]
    s1, s2, s3 = s[..., 0], s[..., 1], s[..., 2]
    rot = np.empty(rpy.shape[:-1] + (3, 3))
    rot[..., 0, 0] = c2 * c3
    rot[..., 0, 1] = -c1 * s3 + s1 * s2 * c3
    rot[..., 0, 2] = s1 * s3 + c1 * s2 * c3
    rot[..., 1, 0] = c2 * s3
    rot[..., 1, 1] = c1 * c3 + s1 * s2 * s3
    rot[..., 1, 2] = -s1 * c3 + c1 * s2 * s3
    rot[..., 2, 0] = -s2
    rot[..., 2, 1] = s1 * c2
    rot[..., 2, 2] = c1 * c2
    return rot


def euler_rate_matrix(rpy: np.ndarray) -> np.ndarray:
    """
    E(q) with omega = E [roll_dot, pitch_dot, yaw_dot]: the angular velocity in {L} axes.

    For R = Rz Ry Rx the columns are the roll axis Rz Ry e_x, the pitch axis Rz e_y and the
    yaw axis e_z, all in base-frame axes.

    :param rpy: (..., 3) roll, pitch, yaw in rad.
    :return: (..., 3, 3).
    """
    rpy = np.asarray(rpy, dtype=float)
    c2, s2 = np.cos(rpy[..., 1]), np.sin(rpy[..., 1])
    c3, s3 = np.cos(rpy[..., 2]), np.sin(rpy[..., 2])
    e = np.zeros(rpy.shape[:-1] + (3, 3))
    e[..., 0, 0] = c2 * c3
    e[..., 1, 0] = c2 * s3
    e[..., 2, 0] = -s2
    e[..., 0, 1] = -s3
    e[..., 1, 1] = c3
    e[..., 2, 2] = 1.0
    return e


def leg_vectors(geometry: Geometry, poses: np.ndarray) -> np.ndarray:
    """Leg vectors R A_i + Q - B_i in base-frame axes, (..., n, 3), m."""
    poses = np.asarray(poses, dtype=float)
    if poses.shape[-1:] != (6,):
        raise ValueError(f'poses: expected shape (..., 6), got {poses.shape}')
    rot = rotation_matrix(poses[..., :3])
    rotated = np.einsum('...jk,ik->...ij', rot, geometry.platform_points)
    return rotated + poses[..., None, 3:] - geometry.base_points


def leg_lengths(geometry: Geometry, poses: np.ndarray) -> np.ndarray:
    """Absolute leg lengths |R A_i + Q - B_i|, (..., n), m."""
    return np.linalg.norm(leg_vectors(geometry, poses), axis=-1)


def inverse_kinematics(geometry: Geometry, poses: np.ndarray) -> np.ndarray:
    """Actuator displacements L_i = |R A_i + Q - B_i| - L0_i, eq. (3), (..., n), m."""
    return leg_lengths(geometry, poses) - geometry.home_lengths


def jacobian(geometry: Geometry, poses: np.ndarray) -> np.ndarray:
    """
    Analytic Jacobian dF/dP of eq. (8), (..., n, 6), m/rad and m/m.

    Row i is [ (R A_i x u_i)^T E(q), u_i^T ] with u_i the unit leg vector: moving the platform
    along Q lengthens leg i by u_i . dQ, and turning it by omega = E dq moves the joint by
    omega x R A_i.
    """
    poses = np.asarray(poses, dtype=float)
    if poses.shape[-1:] != (6,):
        raise ValueError(f'poses: expected shape (..., 6), got {poses.shape}')
    rot = rotation_matrix(poses[..., :3])
    rotated = np.einsum('...jk,ik->...ij', rot, geometry.platform_points)
    legs = rotated + poses[..., None, 3:] - geometry.base_points
    units = legs / np.linalg.norm(legs, axis=-1, keepdims=True)
    moment = np.cross(rotated, units)
    jac = np.empty(poses.shape[:-1] + (geometry.n_legs, 6))
    jac[..., :3] = np.einsum('...ij,...jk->...ik', moment, euler_rate_matrix(poses[..., :3]))
    jac[..., 3:] = units
    return jac


def _rotation(q1: float, q2: float, q3: float) -> Tuple[float, ...]:
    """Eq. (2) in Python floats: the 9 entries of R row by row, then cos and sin of pitch, yaw."""
    c1 = cos(q1)
    s1 = sin(q1)
    c2 = cos(q2)
    s2 = sin(q2)
    c3 = cos(q3)
    s3 = sin(q3)
    s2c3 = s2 * c3
    s2s3 = s2 * s3
    return (c2 * c3, s1 * s2c3 - c1 * s3, c1 * s2c3 + s1 * s3,
            c2 * s3, c1 * c3 + s1 * s2s3, c1 * s2s3 - s1 * c3,
            -s2, s1 * c2, c1 * c2, c2, s2, c3, s3)


class Residual:
    """
    F(P) = f(P) - L_M of eq. (4), and J(P) of eq. (8), for one pose in Python floats.

    :param geometry: the platform.
    """

    __slots__ = ('_legs', 'n_legs')

    def __init__(self, geometry: Geometry) -> None:
        # One tuple of Python floats per leg: numpy scalars would make every operation slow.
        self._legs = tuple(
            tuple(float(v) for v in (*a, *b, l0))
            for a, b, l0 in zip(geometry.platform_points, geometry.base_points,
                                geometry.home_lengths))
        self.n_legs = len(self._legs)

    def __call__(self, pose: Sequence[float], measured: Sequence[float],
                 out: List[float]) -> Tuple[float, float]:
        """
        Write F_i(P) into ``out``; return (max |F_i|, sum F_i^2) in m and m^2.

        Both are inf when any F_i is NaN or infinite.

        :param pose: roll, pitch, yaw (rad), x, y, z (m).
        :param measured: measured displacements L_iM, m.
        :param out: a list of n floats, overwritten.
        """
        q1, q2, q3, x, y, z = pose
        r00, r01, r02, r10, r11, r12, r20, r21, r22, _, _, _, _ = _rotation(q1, q2, q3)
        worst = 0.0
        total = 0.0
        i = 0
        for ax, ay, az, bx, by, bz, l0 in self._legs:
            vx = r00 * ax + r01 * ay + r02 * az + x - bx
            vy = r10 * ax + r11 * ay + r12 * az + y - by
            vz = r20 * ax + r21 * ay + r22 * az + z - bz
            f = sqrt(vx * vx + vy * vy + vz * vz) - l0 - measured[i]  # eq. (3), (4)
            out[i] = f
            total += f * f
            if f < 0.0:
                f = -f
            if f > worst:
                worst = f
            i += 1
        if not total < _INF:  # NaN or overflow: never let a NaN pass a `worst < tol` test
            return _INF, _INF
        return worst, total

    def jacobian_rows(self, pose: Sequence[float]) -> List[List[float]]:
        """J(P) of eq. (8) as n rows of 6 floats (same formula as :func:`jacobian`)."""
        q1, q2, q3, x, y, z = pose
        r00, r01, r02, r10, r11, r12, r20, r21, r22, c2, s2, c3, s3 = _rotation(q1, q2, q3)
        w1x = c2 * c3  # the roll axis Rz Ry e_x; pitch axis (-s3, c3, 0); yaw axis e_z
        w1y = c2 * s3
        rows = []
        for ax, ay, az, bx, by, bz, _ in self._legs:
            px = r00 * ax + r01 * ay + r02 * az
            py = r10 * ax + r11 * ay + r12 * az
            pz = r20 * ax + r21 * ay + r22 * az
            vx = px + x - bx
            vy = py + y - by
            vz = pz + z - bz
            norm = sqrt(vx * vx + vy * vy + vz * vz)
            ux = vx / norm
            uy = vy / norm
            uz = vz / norm
            mx = py * uz - pz * uy
            my = pz * ux - px * uz
            mz = px * uy - py * ux
            rows.append([mx * w1x + my * w1y - mz * s2, my * c3 - mx * s3, mz, ux, uy, uz])
        return rows
