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
What a state estimator wants besides the pose: covariance, velocity and conditioning.

First-order propagation through the Jacobian of eq. (8) at the solved pose: a small change of
the leg displacements dL moves the pose by dP = J+ dL. Conventions of the ROS messages
(REP 103): covariance rows and columns are x, y, z, then rotations about the fixed base axes
X, Y, Z; twist angular velocity is in base-frame axes. Our pose holds roll, pitch, yaw
(R = Rz Ry Rx), so the angular parts go through E(q) (omega = E q_dot).
"""

from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

import numpy as np

from .arrays import Covariance, Jacobians, LegValues, Sensitivity, Vector3
from .geometry import Geometry
from .kinematics import euler_rate_matrix, jacobian, rotation_matrix


def length_variances(stddev_m: Sequence[float], n_legs: int) -> LegValues:
    """
    Return the per-leg variances (m^2) from one standard deviation or one per leg.

    :raises ValueError: naming ``stddev_m`` for another count or a negative/non-finite value.
    """
    sigma = np.asarray(stddev_m, dtype=float).ravel()
    if sigma.size == 1:
        sigma = np.full(n_legs, sigma[0])
    if sigma.size != n_legs:
        raise ValueError(f'stddev_m: 1 or {n_legs} values, got {sigma.size}')
    if not np.all(np.isfinite(sigma)) or np.any(sigma < 0.0):
        raise ValueError('stddev_m: values must be finite and >= 0 m')
    return sigma ** 2


def pose_sensitivity(geometry: Geometry, pose: Sequence[float]) -> Tuple[Sensitivity, float]:
    """Return J+ (6, n) at ``pose`` and the 2-norm condition number of J (eq. 8)."""
    return sensitivity(jacobian(geometry, np.asarray(pose, dtype=float)))


def sensitivity(jac: Jacobians) -> Tuple[Sensitivity, float]:
    """
    Return J+ (6, n) and the 2-norm condition number of ``jac`` (n, 6).

    An exactly singular J gives a pseudoinverse with inf entries and an infinite condition.
    """
    u, sigma, vt = np.linalg.svd(jac, full_matrices=False)
    if sigma[-1] <= sigma[0] * 1e-15:
        return np.full((6, jac.shape[0]), np.inf), math.inf
    return (vt.T / sigma) @ u.T, float(sigma[0] / sigma[-1])


def _ros_order(pose: Sequence[float]) -> Covariance:
    """M with (x, y, z, rot_X, rot_Y, rot_Z) = M dP for dP = (d roll, d pitch, d yaw, dx...)."""
    m = np.zeros((6, 6))
    m[:3, 3:] = np.eye(3)
    m[3:, :3] = euler_rate_matrix(np.asarray(pose[:3], dtype=float))
    return m


def pose_covariance(sensitivity: Sensitivity, pose: Sequence[float],
                    variances_m2: LegValues) -> Covariance:
    """
    Sigma of the pose in the ROS convention, 6x6: M J+ diag(var) J+^T M^T.

    :param sensitivity: J+ from :func:`pose_sensitivity`.
    :param pose: the solved pose (roll, pitch, yaw, x, y, z).
    :param variances_m2: per-leg measurement variances.
    """
    m = _ros_order(pose) @ sensitivity
    return (m * variances_m2) @ m.T


def twist_from_rates(sensitivity: Sensitivity, pose: Sequence[float],
                     rates_m_s: Sequence[float]) -> Tuple[Vector3, Vector3]:
    """Return (linear m/s, angular rad/s), base axes, from the leg rates: P_dot = J+ L_dot."""
    p_dot = sensitivity @ np.asarray(rates_m_s, dtype=float)
    angular = euler_rate_matrix(np.asarray(pose[:3], dtype=float)) @ p_dot[:3]
    return p_dot[3:], angular


def twist_from_poses(previous: Sequence[float], current: Sequence[float],
                     dt_s: float) -> Optional[Tuple[Vector3, Vector3]]:
    """
    Return (linear, angular) velocity between two poses ``dt_s`` apart, or None if dt <= 0.

    Angular velocity is the rotation R_cur R_prev^T (axis-angle, base axes) over dt.
    """
    if not dt_s > 0.0:
        return None
    prev = np.asarray(previous, dtype=float)
    cur = np.asarray(current, dtype=float)
    delta = rotation_matrix(cur[:3]) @ rotation_matrix(prev[:3]).T
    cos_angle = max(-1.0, min(1.0, 0.5 * (np.trace(delta) - 1.0)))
    angle = math.acos(cos_angle)
    skew = 0.5 * np.array([delta[2, 1] - delta[1, 2], delta[0, 2] - delta[2, 0],
                           delta[1, 0] - delta[0, 1]])
    axis_angle = skew * (angle / math.sin(angle)) if angle > 1e-12 else skew
    return (cur[3:] - prev[3:]) / dt_s, axis_angle / dt_s
