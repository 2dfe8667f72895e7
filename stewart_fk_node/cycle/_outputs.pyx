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
Every output of a converged cycle as CDR bytes, compiled: see :mod:`.outputs` (the slots).
"""

from libc.stdint cimport int64_t
from libc.string cimport memcpy, strlen

from ..core._clock cimport monotonic_ns
from ..core._estimates cimport (covariance, NO_C, serving_pinv, SOLVER_C, track_interval,
                                twist_from_poses, twist_from_rates)
from ..core._kernel cimport Quaternion, quaternion, Rotation, rotation
from ..wire._text cimport begin_string, end_string, put_int, put_number, put_string, put_text

# Where the writers keep their numbers in the ``numbers`` scratch (outputs.py's _POSE7 ...).
cdef enum:
    NUMBERS_POSE7 = 0
    NUMBERS_COVARIANCE = 7
    NUMBERS_TWIST = 43
    NUMBERS_END = 49


def constants():
    """Return the slots, columns and codes as this module compiles them (outputs' names)."""
    return dict(POSE=SLOT_POSE, TF=SLOT_TF, COV=SLOT_COV, TWIST=SLOT_TWIST, STATS=SLOT_STATS,
                MARKERS=SLOT_MARKERS, START=START, SIZE=SIZE, DATA_AT=DATA_AT, WANT=WANT,
                WRITTEN=WRITTEN, MARKERS_DUE_NS=MARKERS_DUE_NS,
                MARKERS_PERIOD_NS=MARKERS_PERIOD_NS, MARKER_STAMPS=MARKER_STAMPS,
                LEGS_POINTS=LEGS_POINTS, PLATFORM_POINTS=PLATFORM_POINTS, WARM=WARM,
                RATES_VALID=RATES_VALID, RATES_NONE=RATES_NONE, RATES_BAD=RATES_BAD,
                _POSE7=NUMBERS_POSE7, _COVARIANCE=NUMBERS_COVARIANCE, _TWIST=NUMBERS_TWIST,
                _NUMBERS=NUMBERS_END)


cdef void put_stamp(unsigned char* out, int64_t at, int64_t sec, int64_t nanosec) noexcept nogil:
    """Write builtin_interfaces/Time (int32 sec, uint32 nanosec) at ``at``."""
    cdef int k
    for k in range(4):
        out[at + k] = (sec >> (8 * k)) & 0xFF
        out[at + 4 + k] = (nanosec >> (8 * k)) & 0xFF


cdef void put_doubles(unsigned char* out, int64_t at, const double[::1] numbers, int64_t first,
                      int64_t count) noexcept nogil:
    """Copy ``count`` doubles of ``numbers`` from ``first`` (little-endian host) to ``at``."""
    memcpy(out + at, &numbers[first], 8 * count)


cdef void put_pose7(unsigned char* out, int64_t at, const double[::1] pose,
                    double[::1] numbers) noexcept nogil:
    """Write x, y, z (m) and the quaternion x, y, z, w of eq. (2) of ``pose`` at ``at``."""
    cdef Quaternion q = quaternion(pose[0], pose[1], pose[2])
    numbers[0] = pose[3]
    numbers[1] = pose[4]
    numbers[2] = pose[5]
    numbers[3] = q.x
    numbers[4] = q.y
    numbers[5] = q.z
    numbers[6] = q.w
    put_doubles(out, at, numbers, 0, 7)


cdef void put_markers(unsigned char* out, int64_t start, const int64_t[::1] offsets,
                      const double[:, ::1] legs, const double[::1] pose, int64_t sec,
                      int64_t nanosec, double[::1] numbers) noexcept nogil:
    """
    Write the stamps and the moving points of the markers slot at ``start``: R A_i + Q.

    ``numbers``: scratch of at least 3 (n + 1) doubles.
    """
    cdef Py_ssize_t n = legs.shape[0], i, row, k
    cdef Rotation rot = rotation(&pose[0])
    for k in range(MARKER_STAMPS):
        put_stamp(out, start + offsets[k], sec, nanosec)
    for i in range(n):
        for row in range(3):
            numbers[3 * i + row] = (rot.r[3 * row] * legs[i, 0] + rot.r[3 * row + 1] * legs[i, 1]
                                    + rot.r[3 * row + 2] * legs[i, 2] + pose[3 + row])
    for row in range(3):  # the outline is closed: the first joint again
        numbers[3 * n + row] = numbers[row]
    put_doubles(out, start + offsets[PLATFORM_POINTS], numbers, 0, 3 * (n + 1))
    for i in range(n):  # the second point of each leg's pair
        put_doubles(out, start + offsets[LEGS_POINTS] + 48 * i + 24, numbers, 3 * i, 3)


cdef int64_t put_word(unsigned char* out, int64_t pos, const char* word) noexcept nogil:
    return put_text(out, pos, <const unsigned char*>word, strlen(word))


cdef int64_t put_stats_values(unsigned char* out, int64_t pos, int64_t gnrmd_iterations,
                              int64_t simplified_iterations, int64_t factorizations,
                              int64_t solve_ns, double worst, double threshold,
                              double condition, const unsigned char[::1] keys,
                              const int64_t[::1] key_offsets, int64_t how) noexcept nogil:
    """
    Append the stats' key-value pairs of a converged cycle (STATS_KEYS order).

    ``how``: WARM, or how the cold start began (1 + source + 2 jump, see outputs). The same
    text as diagnostics.stats_fields (a test holds them): ``keys`` holds the keys' bytes back
    to back, key k from ``key_offsets[k]``.
    """
    cdef Py_ssize_t k
    cdef int64_t data_at, jump
    for k in range(key_offsets.shape[0] - 1):
        pos = put_string(out, pos, &keys[key_offsets[k]], key_offsets[k + 1] - key_offsets[k])
        data_at = begin_string(out, pos)
        if k == 0:
            pos = put_int(out, data_at, gnrmd_iterations + simplified_iterations)
        elif k == 1:
            pos = put_int(out, data_at, gnrmd_iterations)
        elif k == 2:
            pos = put_int(out, data_at, simplified_iterations)
        elif k == 3:
            pos = put_int(out, data_at, factorizations)
        elif k == 4:
            pos = put_number(out, data_at, solve_ns * 1e-3, 1, True)
        elif k == 5:
            pos = put_number(out, data_at, worst, 3, False)
        elif k == 6:
            pos = put_word(out, data_at, 'True' if how != WARM else 'False')
        elif k == 7:
            if how == WARM:
                pos = put_word(out, data_at, 'previous')
            else:
                pos = put_word(out, data_at, 'network' if (how - 1) % 2 == 0 else 'centre')
        elif k == 8:
            pos = put_number(out, data_at, threshold, 6, False)
        elif k == 9:
            pos = put_number(out, data_at, condition, 4, False)
        else:
            jump = 0 if how == WARM else (how - 1) // 2
            pos = put_word(out, data_at, 'input' if jump == 1 else
                           'branch' if jump == 2 else '')
        pos = end_string(out, data_at, pos)
    return pos


cdef void write_estimates(unsigned char* buffer, int64_t[:, ::1] slots, int64_t sec,
                          int64_t nanosec, const double[:, ::1] legs, const double[::1] pose,
                          const double[:, ::1] cols, const double[:, ::1] jac,
                          double[:, ::1] work, bint have_cols, int64_t rates_state,
                          const double[:, ::1] per_leg, double[:, ::1] est,
                          const double[:, ::1] track, const int64_t[::1] stamps,
                          double[::1] numbers) noexcept nogil:
    """
    Write the wanted covariance and twist slots of the solved ``pose`` (see outputs).

    ``per_leg`` (2, n): the leg rates (m/s, leg order; valid when ``rates_state`` is
    RATES_VALID), then the variances of the leg measurements (m^2). ``numbers`` holds the
    pose's 7 doubles already.
    """
    cdef Py_ssize_t n = legs.shape[0]
    cdef bint want_cov = slots[SLOT_COV, WANT] != 0
    cdef bint want_twist = slots[SLOT_TWIST, WANT] != 0
    cdef int64_t which = NO_C
    cdef const double[:, ::1] pinv
    if want_cov or (want_twist and rates_state == RATES_VALID):
        which = serving_pinv(legs, pose, cols, jac, have_cols, est, work)
    if which == SOLVER_C:  # statements, not a conditional expression: see design.md
        pinv = cols
    else:
        pinv = est[n:2 * n]
    if want_cov and which != NO_C:
        covariance(pinv, pose, per_leg[1], work, numbers[NUMBERS_COVARIANCE:NUMBERS_TWIST])
        put_stamp(buffer, slots[SLOT_COV, START] + 4, sec, nanosec)
        put_doubles(buffer, slots[SLOT_COV, DATA_AT], numbers, NUMBERS_POSE7, 43)
        slots[SLOT_COV, WRITTEN] = slots[SLOT_COV, SIZE]
    if not want_twist:
        return
    if rates_state == RATES_VALID:
        if which == NO_C:
            return
        twist_from_rates(pinv, pose, per_leg[0], numbers[NUMBERS_TWIST:NUMBERS_END])
    elif not twist_from_poses(track[0], track[1], track_interval(stamps),
                              numbers[NUMBERS_TWIST:NUMBERS_END]):
        return
    put_stamp(buffer, slots[SLOT_TWIST, START] + 4, sec, nanosec)
    put_doubles(buffer, slots[SLOT_TWIST, DATA_AT], numbers, NUMBERS_TWIST, 6)
    slots[SLOT_TWIST, WRITTEN] = slots[SLOT_TWIST, SIZE]


cdef bint markers_due(int64_t[::1] control) noexcept nogil:
    """Tell whether the markers are due now; if so, they are next due a period later."""
    cdef int64_t now = monotonic_ns()
    if now < control[MARKERS_DUE_NS]:
        return False
    control[MARKERS_DUE_NS] = now + control[MARKERS_PERIOD_NS]
    return True


cdef void write_others(unsigned char* buffer, int64_t[:, ::1] slots, int64_t[::1] control,
                       int64_t sec, int64_t nanosec, const double[:, ::1] legs,
                       const double[::1] pose, const unsigned char[::1] keys,
                       const int64_t[::1] key_offsets, const int64_t[::1] marker_offsets,
                       double[::1] numbers, int64_t gnrmd_iterations,
                       int64_t simplified_iterations, int64_t factorizations, int64_t solve_ns,
                       double worst, double condition, double threshold,
                       int64_t how) noexcept nogil:
    """Write the wanted stats and, when due, the markers (``how``: WARM, see outputs)."""
    cdef int64_t start, end
    if slots[SLOT_STATS, WANT] != 0:
        start = slots[SLOT_STATS, START]
        put_stamp(buffer, start + 4, sec, nanosec)
        end = put_stats_values(buffer, slots[SLOT_STATS, DATA_AT], gnrmd_iterations,
                               simplified_iterations, factorizations, solve_ns, worst,
                               threshold, condition, keys, key_offsets, how)
        slots[SLOT_STATS, WRITTEN] = end - start
    if slots[SLOT_MARKERS, WANT] != 0 and markers_due(control):
        put_markers(buffer, slots[SLOT_MARKERS, START], marker_offsets, legs, pose, sec,
                    nanosec, numbers)
        slots[SLOT_MARKERS, WRITTEN] = slots[SLOT_MARKERS, SIZE]


# -- Python face (tests) --



def py_markers_due(int64_t[::1] control):
    """Whether the markers are due now (then next due a period later)."""
    return markers_due(control)


def py_write_estimates(unsigned char[::1] buffer, int64_t[:, ::1] slots, int64_t sec,
                       int64_t nanosec, const double[:, ::1] legs, const double[::1] pose,
                       const double[:, ::1] cols, const double[:, ::1] jac,
                       double[:, ::1] work, bint have_cols, int64_t rates_state,
                       const double[:, ::1] per_leg, double[:, ::1] est,
                       const double[:, ::1] track, const int64_t[::1] stamps,
                       double[::1] numbers):
    """Write the wanted covariance and twist slots of the solved ``pose``."""
    write_estimates(&buffer[0], slots, sec, nanosec, legs, pose, cols, jac, work, have_cols,
                    rates_state, per_leg, est, track, stamps, numbers)


def py_put_markers(unsigned char[::1] out, int64_t start, const int64_t[::1] offsets,
                   const double[:, ::1] legs, const double[::1] pose, int64_t sec,
                   int64_t nanosec, double[::1] numbers):
    """Write the markers' stamps and moving points at ``start`` (the general way's)."""
    put_markers(&out[0], start, offsets, legs, pose, sec, nanosec, numbers)
