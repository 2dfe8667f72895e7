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
Inverse kinematics, eq. (3), and the Jacobian of F, eq. (8).

Two forms of the same formulas:

- numpy functions that take any number of poses at once (``poses`` of shape (..., 6)): used for
  the Jacobian, training data, batch checks and anything not on the per-cycle hot path;
- :class:`Residual`, F(P) = f(P) - L_M of eq. (4) and J(P) for one pose, from the compiled
  per-cycle kernel (:mod:`.kernel`) the solvers run. Tests hold the two forms to each other.
"""

from __future__ import annotations

from typing import List, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike

from . import kernel
from .arrays import Jacobians, LegValuesOf, PointsOf, Rotations
from .geometry import Geometry


def rotation_matrix(rpy: ArrayLike) -> Rotations:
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


def euler_rate_matrix(rpy: ArrayLike) -> Rotations:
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


def platform_joints(geometry: Geometry, poses: ArrayLike) -> PointsOf:
    """Platform joints R A_i + Q in the base frame, (..., n, 3), m."""
    poses = np.asarray(poses, dtype=float)
    if poses.shape[-1:] != (6,):
        raise ValueError(f'poses: expected shape (..., 6), got {poses.shape}')
    rot = rotation_matrix(poses[..., :3])
    return np.einsum('...jk,ik->...ij', rot, geometry.platform_points) + poses[..., None, 3:]


def leg_vectors(geometry: Geometry, poses: ArrayLike) -> PointsOf:
    """Leg vectors R A_i + Q - B_i in base-frame axes, (..., n, 3), m."""
    return platform_joints(geometry, poses) - geometry.base_points


def leg_lengths(geometry: Geometry, poses: ArrayLike) -> LegValuesOf:
    """Absolute leg lengths |R A_i + Q - B_i|, (..., n), m."""
    return np.linalg.norm(leg_vectors(geometry, poses), axis=-1)


def inverse_kinematics(geometry: Geometry, poses: ArrayLike) -> LegValuesOf:
    """Actuator displacements L_i = |R A_i + Q - B_i| - L0_i, eq. (3), (..., n), m."""
    return leg_lengths(geometry, poses) - geometry.home_lengths


def jacobian(geometry: Geometry, poses: ArrayLike) -> Jacobians:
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


class Residual:
    """
    F(P) = f(P) - L_M of eq. (4), and J(P) of eq. (8), for one pose (the compiled kernel).

    The per-pose form of the numpy functions above, for callers outside the solvers' loop;
    tests hold the two forms to each other.

    :param geometry: the platform.
    """

    __slots__ = ('legs', 'n_legs', '_pose', '_measured', '_out', '_jac')

    def __init__(self, geometry: Geometry) -> None:
        self.legs = kernel.leg_table(geometry.platform_points, geometry.base_points,
                                     geometry.home_lengths)
        self.n_legs = geometry.n_legs
        self._pose = np.zeros(6)
        self._measured = np.zeros(self.n_legs)
        self._out = np.zeros(self.n_legs)
        self._jac = np.zeros((self.n_legs, 6))

    def __call__(self, pose: Sequence[float], measured: Sequence[float],
                 out: List[float]) -> Tuple[float, float]:
        """
        Write F_i(P) into ``out``; return (max |F_i|, sum F_i^2) in m and m^2.

        Both are inf when any F_i is NaN or infinite.

        :param pose: roll, pitch, yaw (rad), x, y, z (m).
        :param measured: measured displacements L_iM, m.
        :param out: n floats (a list or an array), overwritten.
        """
        self._pose[:] = pose
        self._measured[:] = measured
        result = kernel.residual(self.legs, self._pose, self._measured, self._out)
        out[:] = self._out.tolist()
        return result

    def jacobian_rows(self, pose: Sequence[float]) -> Jacobians:
        """J(P) of eq. (8), (n, 6) (same formula as :func:`jacobian`)."""
        self._pose[:] = pose
        kernel.jacobian(self.legs, self._pose, self._jac)
        return self._jac.copy()
