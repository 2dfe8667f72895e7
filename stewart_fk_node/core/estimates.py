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
The estimator outputs compiled for the warm cycle: a J+ that serves, covariance and twist.

:mod:`.uncertainty` is the numpy reference (an SVD at the exact pose; tests hold these equal
to it). These run inside the node's compiled cycle from what the cycle already has: the
solver's C = J+(P_c) in ``cols`` with J(P_c) in ``jac``, where the last factorization left
them.

Which J+ serves at the solved pose P: a pair (J(P_c), C) with

    rho = ||J(P) - J(P_c)||_1 ||C||_1 <= :data:`ESTIMATE_TOLERANCE`

(1-norms, C as the 6 x n matrix). First the solver's pair, then the estimator's own, else the
estimator's pair is renewed at P (the solver's state is never touched). To first order,
J+(P) = C - C dJ C for six legs, plus a term no larger for n > 6, so the J+ used is within
2 rho of J+(P), relative: the twist from leg rates within 0.2 %, the covariance (two factors
of J+) within 0.4 %. Units as in :mod:`.uncertainty`: m, rad, base-frame axes, ROS order.

Array layouts (besides :mod:`.kernel`'s):

- ``est`` (3n + 1, 6): rows [0, n) the estimator's J, [n, 2n) its C by columns, [2n, 3n)
  J(P) scratch, row 3n :data:`HAVE_OWN` and :data:`RENEWALS`;
- ``track`` (2, 6): the previous and the current solved pose; ``stamps`` int64 (3,): their
  stamps (ns, :data:`NO_STAMP` when unknown), then how many of the two rows hold a pose.
"""

import math

from numba import njit
import numpy as np

from .kernel import _rotation, jacobian, pseudoinverse, SINGULAR_CONDITION

# The largest rho = ||dJ||_1 ||C||_1 at which a C still serves the estimates (see the module).
ESTIMATE_TOLERANCE = 1e-3

# Which C serves (serving_pinv's answer).
SOLVER_C = 0
OWN_C = 1
NO_C = -1  # J(P) singular: no estimate

# Columns of est's last row.
HAVE_OWN = 0
RENEWALS = 1

# A track stamp that is not known (a pose solved without a stamp); the entry of ``stamps``
# that counts the poses held (0 clears the track).
NO_STAMP = np.iinfo(np.int64).min
TRACKED = 2

_A1 = 'float64[::1]'
_A2 = 'float64[:, ::1]'


def estimate_array(n_legs: int) -> np.ndarray:
    """Return a fresh ``est`` array for ``n_legs`` legs (no own C yet)."""
    return np.zeros((3 * n_legs + 1, 6))


def track_arrays() -> tuple:
    """Return a fresh, empty (``track``, ``stamps``)."""
    return np.zeros((2, 6)), np.array([NO_STAMP, NO_STAMP, 0], dtype=np.int64)


@njit(f'float64({_A2}, {_A2}, {_A2})', cache=True, nogil=True)
def staleness(jac_now, jac_c, cols):
    """Return rho = ||J(P) - J(P_c)||_1 ||C||_1 (C by columns in ``cols``)."""
    n = cols.shape[0]
    change = 0.0
    for k in range(6):
        acc = 0.0
        for i in range(n):
            acc += abs(jac_now[i, k] - jac_c[i, k])
        change = max(change, acc)
    norm_c = 0.0
    for j in range(n):
        acc = 0.0
        for k in range(6):
            acc += abs(cols[j, k])
        norm_c = max(norm_c, acc)
    return change * norm_c


@njit(f'int64({_A2}, {_A1}, {_A2}, {_A2}, boolean, {_A2}, {_A2})', cache=True, nogil=True)
def serving_pinv(legs, pose, cols, jac, have_cols, est, work):
    """
    Choose the C that serves at ``pose`` (see the module), renewing the estimator's if needed.

    :param cols: the solver's C, by columns; ``jac``: J where it was factorized.
    :param have_cols: whether that pair is valid (the solver's HAVE_COLS).
    :param work: Gauss-Jordan scratch (6, 6 + n), e.g. the solver's.
    :return: :data:`SOLVER_C`, :data:`OWN_C` (``est`` rows [n, 2n)) or :data:`NO_C`.
    """
    n = legs.shape[0]
    now = est[2 * n:3 * n]
    info = est[3 * n]
    jacobian(legs, pose, now)
    if have_cols and staleness(now, jac, cols) <= ESTIMATE_TOLERANCE:
        return SOLVER_C
    own_jac = est[0:n]
    own_cols = est[n:2 * n]
    if info[HAVE_OWN] != 0.0 and staleness(now, own_jac, own_cols) <= ESTIMATE_TOLERANCE:
        return OWN_C
    condition = pseudoinverse(legs, pose, own_jac, own_cols, work)  # eq. (10) at P
    info[RENEWALS] += 1.0
    if not condition <= SINGULAR_CONDITION:
        info[HAVE_OWN] = 0.0
        return NO_C
    info[HAVE_OWN] = 1.0
    return OWN_C


@njit('UniTuple(float64, 6)(float64, float64, float64[::1])', cache=True, nogil=True,
      inline='always')
def _ros_order(pitch, yaw, p):
    """
    Return M p for p in pose order (d roll, d pitch, d yaw, dx, dy, dz) (or their rates).

    ROS order: x, y, z, then rotations about the base axes X, Y, Z: E(q) times the Euler
    parts, whose columns are the roll axis (c2 c3, c2 s3, -s2), the pitch axis (-s3, c3, 0)
    and the yaw axis e_z.
    """
    c2 = math.cos(pitch)
    s2 = math.sin(pitch)
    c3 = math.cos(yaw)
    s3 = math.sin(yaw)
    return (p[3], p[4], p[5], c2 * c3 * p[0] - s3 * p[1], c2 * s3 * p[0] + c3 * p[1],
            -s2 * p[0] + p[2])


@njit(f'void({_A2}, {_A1}, {_A1}, {_A2}, {_A1})', cache=True, nogil=True)
def covariance(cols, pose, variances, scratch, out):
    """
    Write Sigma = M C diag(var) C^T M^T (ROS order, 6 x 6 row by row) into ``out`` (36,).

    M: :func:`_ros_order`. ``scratch``: (6, >= n), holds M C.
    """
    n = cols.shape[0]
    for j in range(n):
        (scratch[0, j], scratch[1, j], scratch[2, j], scratch[3, j], scratch[4, j],
         scratch[5, j]) = _ros_order(pose[1], pose[2], cols[j])
    for a in range(6):
        for b in range(a, 6):
            acc = 0.0
            for j in range(n):
                acc += scratch[a, j] * variances[j] * scratch[b, j]
            out[6 * a + b] = acc
            out[6 * b + a] = acc


@njit(f'void({_A2}, {_A1}, {_A1}, {_A1})', cache=True, nogil=True)
def twist_from_rates(cols, pose, rates, out):
    """
    Write the twist (linear m/s, then angular rad/s, base axes) of leg rates into ``out`` (6,).

    P_dot = C L_dot (``rates`` in leg order, m/s), in ROS order by :func:`_ros_order`.
    """
    for k in range(6):
        out[k] = 0.0
    for j in range(cols.shape[0]):
        rate = rates[j]
        for k in range(6):
            out[k] += cols[j, k] * rate
    out[0], out[1], out[2], out[3], out[4], out[5] = _ros_order(pose[1], pose[2], out)


@njit(f'boolean({_A1}, {_A1}, float64, {_A1})', cache=True, nogil=True)
def twist_from_poses(previous, current, dt_s, out):
    """
    Write the mean twist between two poses ``dt_s`` apart into ``out``; False if dt <= 0.

    Linear: the origin's displacement over dt; angular: the rotation R_cur R_prev^T as axis
    times angle (base axes) over dt.
    """
    if not dt_s > 0.0:
        return False
    a = _rotation(previous)
    b = _rotation(current)

    def entry(r, c):  # (R_cur R_prev^T)[r, c]
        return b[3 * r] * a[3 * c] + b[3 * r + 1] * a[3 * c + 1] + b[3 * r + 2] * a[3 * c + 2]

    cos_angle = max(-1.0, min(1.0, 0.5 * (entry(0, 0) + entry(1, 1) + entry(2, 2) - 1.0)))
    angle = math.acos(cos_angle)
    scale = angle / math.sin(angle) if angle > 1e-12 else 1.0
    scale *= 0.5 / dt_s
    for k in range(3):
        out[k] = (current[3 + k] - previous[3 + k]) / dt_s
    out[3] = (entry(2, 1) - entry(1, 2)) * scale
    out[4] = (entry(0, 2) - entry(2, 0)) * scale
    out[5] = (entry(1, 0) - entry(0, 1)) * scale
    return True


@njit(f'void({_A2}, int64[::1], {_A1}, int64)', cache=True, nogil=True)
def track_push(track, stamps, pose, stamp_ns):
    """Make the current pose the previous one and ``pose`` (stamped ``stamp_ns``) current."""
    for k in range(6):
        track[0, k] = track[1, k]
        track[1, k] = pose[k]
    stamps[0] = stamps[1]
    stamps[1] = stamp_ns
    stamps[TRACKED] = min(stamps[TRACKED] + 1, 2)


@njit('float64(int64[::1])', cache=True, nogil=True)
def track_interval(stamps):
    """Return the time from the previous to the current pose, s; 0 when not known."""
    if stamps[TRACKED] < 2 or stamps[0] == NO_STAMP or stamps[1] == NO_STAMP:
        return 0.0
    return (stamps[1] - stamps[0]) * 1e-9
