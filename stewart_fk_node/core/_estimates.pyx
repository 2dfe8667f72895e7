# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
# cython: cdivision=True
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
The estimator outputs, compiled: the J+ that serves, covariance and twist.

See :mod:`.estimates` (the choice of J+, the array layouts, the units).
"""

from libc.math cimport acos, cos, fabs, sin
from libc.stdint cimport int64_t, INT64_MIN

from ._kernel cimport jacobian, pseudoinverse, Rotation, rotation

# The largest rho = ||dJ||_1 ||C||_1 at which a C still serves (estimates.ESTIMATE_TOLERANCE).
cdef double ESTIMATE_TOLERANCE = 1e-3
cdef double SINGULAR_CONDITION = 1e8
cdef int64_t NO_STAMP = INT64_MIN


def constants():
    """Return the codes and entries as this module compiles them (estimates' names)."""
    return dict(SOLVER_C=SOLVER_C, OWN_C=OWN_C, NO_C=NO_C, HAVE_OWN=HAVE_OWN,
                RENEWALS=RENEWALS, TRACKED=TRACKED, ESTIMATE_TOLERANCE=ESTIMATE_TOLERANCE,
                NO_STAMP=NO_STAMP)


cdef double staleness(const double[:, ::1] jac_now, const double[:, ::1] jac_c,
                      const double[:, ::1] cols) noexcept nogil:
    """Return rho = ||J(P) - J(P_c)||_1 ||C||_1 (C by columns in ``cols``)."""
    cdef Py_ssize_t n = cols.shape[0], i, j, k
    cdef double change = 0.0, norm_c = 0.0, acc
    for k in range(6):
        acc = 0.0
        for i in range(n):
            acc += fabs(jac_now[i, k] - jac_c[i, k])
        if acc > change:
            change = acc
    for j in range(n):
        acc = 0.0
        for k in range(6):
            acc += fabs(cols[j, k])
        if acc > norm_c:
            norm_c = acc
    return change * norm_c


cdef int64_t serving_pinv(const double[:, ::1] legs, const double[::1] pose,
                          const double[:, ::1] cols, const double[:, ::1] jac, bint have_cols,
                          double[:, ::1] est, double[:, ::1] work) noexcept nogil:
    """
    Choose the C that serves at ``pose`` (see estimates), renewing the estimator's if needed.

    ``cols``: the solver's C, by columns; ``jac``: J where it was factorized; ``have_cols``:
    whether that pair is valid. Return SOLVER_C, OWN_C (``est`` rows [n, 2n)) or NO_C.
    """
    cdef Py_ssize_t n = legs.shape[0]
    cdef double[:, ::1] now = est[2 * n:3 * n]
    cdef double condition
    jacobian(&legs[0, 0], n, &pose[0], &now[0, 0])
    if have_cols and staleness(now, jac, cols) <= ESTIMATE_TOLERANCE:
        return SOLVER_C
    if est[3 * n, HAVE_OWN] != 0.0 and staleness(now, est[0:n], est[n:2 * n]) \
            <= ESTIMATE_TOLERANCE:
        return OWN_C
    condition = pseudoinverse(&legs[0, 0], n, &pose[0], &est[0, 0], &est[n, 0],
                              &work[0, 0])  # eq. (10) at P
    est[3 * n, RENEWALS] += 1.0
    if not condition <= SINGULAR_CONDITION:
        est[3 * n, HAVE_OWN] = 0.0
        return NO_C
    est[3 * n, HAVE_OWN] = 1.0
    return OWN_C


cdef inline void ros_order(double pitch, double yaw, const double* p, double* out) noexcept nogil:
    """
    Write M p for p in pose order (d roll, d pitch, d yaw, dx, dy, dz) (or their rates).

    ROS order: x, y, z, then rotations about the base axes X, Y, Z: E(q) times the Euler
    parts, whose columns are the roll axis (c2 c3, c2 s3, -s2), the pitch axis (-s3, c3, 0)
    and the yaw axis e_z. ``out`` may not be ``p``.
    """
    cdef double c2 = cos(pitch), s2 = sin(pitch), c3 = cos(yaw), s3 = sin(yaw)
    out[0] = p[3]
    out[1] = p[4]
    out[2] = p[5]
    out[3] = c2 * c3 * p[0] - s3 * p[1]
    out[4] = c2 * s3 * p[0] + c3 * p[1]
    out[5] = -s2 * p[0] + p[2]


cdef void covariance(const double[:, ::1] cols, const double[::1] pose,
                     const double[::1] variances, double[:, ::1] scratch,
                     double[::1] out) noexcept nogil:
    """
    Write Sigma = M C diag(var) C^T M^T (ROS order, 6 x 6 row by row) into ``out`` (36,).

    M: :func:`ros_order`. ``scratch``: (6, >= n), holds M C.
    """
    cdef Py_ssize_t n = cols.shape[0], j, a, b
    cdef double column[6]
    cdef double acc
    for j in range(n):
        ros_order(pose[1], pose[2], &cols[j, 0], column)
        for a in range(6):
            scratch[a, j] = column[a]
    for a in range(6):
        for b in range(a, 6):
            acc = 0.0
            for j in range(n):
                acc += scratch[a, j] * variances[j] * scratch[b, j]
            out[6 * a + b] = acc
            out[6 * b + a] = acc


cdef void twist_from_rates(const double[:, ::1] cols, const double[::1] pose,
                           const double[::1] rates, double[::1] out) noexcept nogil:
    """
    Write the twist (linear m/s, then angular rad/s, base axes) of leg rates into ``out`` (6,).

    P_dot = C L_dot (``rates`` in leg order, m/s), in ROS order by :func:`ros_order`.
    """
    cdef double rate_of_pose[6]
    cdef double twist[6]
    cdef double rate
    cdef Py_ssize_t j, k
    for k in range(6):
        rate_of_pose[k] = 0.0
    for j in range(cols.shape[0]):
        rate = rates[j]
        for k in range(6):
            rate_of_pose[k] += cols[j, k] * rate
    ros_order(pose[1], pose[2], rate_of_pose, twist)
    for k in range(6):
        out[k] = twist[k]


cdef inline double entry(const Rotation* b, const Rotation* a, int r, int c) noexcept nogil:
    """(R_cur R_prev^T)[r, c]."""
    return (b.r[3 * r] * a.r[3 * c] + b.r[3 * r + 1] * a.r[3 * c + 1]
            + b.r[3 * r + 2] * a.r[3 * c + 2])


cdef bint twist_from_poses(const double[::1] previous, const double[::1] current, double dt_s,
                           double[::1] out) noexcept nogil:
    """
    Write the mean twist between two poses ``dt_s`` apart into ``out``; False if dt <= 0.

    Linear: the origin's displacement over dt; angular: the rotation R_cur R_prev^T as axis
    times angle (base axes) over dt.
    """
    if not dt_s > 0.0:
        return False
    cdef Rotation a = rotation(&previous[0])
    cdef Rotation b = rotation(&current[0])
    cdef double cos_angle = 0.5 * (entry(&b, &a, 0, 0) + entry(&b, &a, 1, 1)
                                   + entry(&b, &a, 2, 2) - 1.0)
    cdef double angle, scale
    cdef Py_ssize_t k
    cos_angle = max(-1.0, min(1.0, cos_angle))
    angle = acos(cos_angle)
    scale = angle / sin(angle) if angle > 1e-12 else 1.0
    scale *= 0.5 / dt_s
    for k in range(3):
        out[k] = (current[3 + k] - previous[3 + k]) / dt_s
    out[3] = (entry(&b, &a, 2, 1) - entry(&b, &a, 1, 2)) * scale
    out[4] = (entry(&b, &a, 0, 2) - entry(&b, &a, 2, 0)) * scale
    out[5] = (entry(&b, &a, 1, 0) - entry(&b, &a, 0, 1)) * scale
    return True


cdef void track_push(double[:, ::1] track, int64_t[::1] stamps, const double[::1] pose,
                     int64_t stamp_ns) noexcept nogil:
    """Make the current pose the previous one and ``pose`` (stamped ``stamp_ns``) current."""
    cdef Py_ssize_t k
    for k in range(6):
        track[0, k] = track[1, k]
        track[1, k] = pose[k]
    stamps[0] = stamps[1]
    stamps[1] = stamp_ns
    stamps[TRACKED] = min(stamps[TRACKED] + 1, 2)


cdef double track_interval(const int64_t[::1] stamps) noexcept nogil:
    """Return the time from the previous to the current pose, s; 0 when not known."""
    if stamps[TRACKED] < 2 or stamps[0] == NO_STAMP or stamps[1] == NO_STAMP:
        return 0.0
    return (stamps[1] - stamps[0]) * 1e-9


# -- Python face (tests, the reference comparisons) --

def py_staleness(const double[:, ::1] jac_now, const double[:, ::1] jac_c,
                 const double[:, ::1] cols):
    """rho = ||J(P) - J(P_c)||_1 ||C||_1."""
    return staleness(jac_now, jac_c, cols)


def py_serving_pinv(const double[:, ::1] legs, const double[::1] pose,
                    const double[:, ::1] cols, const double[:, ::1] jac, bint have_cols,
                    double[:, ::1] est, double[:, ::1] work):
    """The C that serves at ``pose``: SOLVER_C, OWN_C or NO_C."""
    return serving_pinv(legs, pose, cols, jac, have_cols, est, work)


def py_covariance(const double[:, ::1] cols, const double[::1] pose,
                  const double[::1] variances, double[:, ::1] scratch, double[::1] out):
    """The pose covariance (ROS order, row by row) into ``out`` (36,)."""
    covariance(cols, pose, variances, scratch, out)


def py_twist_from_rates(const double[:, ::1] cols, const double[::1] pose,
                        const double[::1] rates, double[::1] out):
    """The twist of leg rates into ``out`` (6,)."""
    twist_from_rates(cols, pose, rates, out)


def py_twist_from_poses(const double[::1] previous, const double[::1] current, double dt_s,
                        double[::1] out):
    """The mean twist between two poses into ``out``; False if dt <= 0."""
    return twist_from_poses(previous, current, dt_s, out)


def py_track_push(double[:, ::1] track, int64_t[::1] stamps, const double[::1] pose,
                  int64_t stamp_ns):
    """Push ``pose`` (stamped ``stamp_ns``) on the track."""
    track_push(track, stamps, pose, stamp_ns)


def py_track_interval(const int64_t[::1] stamps):
    """The time from the previous to the current pose, s; 0 when not known."""
    return track_interval(stamps)
