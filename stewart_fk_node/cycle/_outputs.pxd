# cython: language_level=3
"""Declarations of the compiled output writers (see _outputs.pyx)."""

from libc.stdint cimport int64_t

cdef enum:
    # slots, their columns, the control entries (outputs.py names the same numbers)
    SLOT_POSE = 0
    SLOT_TF = 1
    SLOT_COV = 2
    SLOT_TWIST = 3
    SLOT_STATS = 4
    SLOT_MARKERS = 5
    START = 0
    SIZE = 1
    DATA_AT = 2
    WANT = 3
    WRITTEN = 4
    MARKERS_DUE_NS = 0
    MARKERS_PERIOD_NS = 1
    MARKER_STAMPS = 3
    LEGS_POINTS = 3
    PLATFORM_POINTS = 4
    WARM = 0
    RATES_VALID = 1
    RATES_NONE = 0
    RATES_BAD = -1


cdef void put_stamp(unsigned char* out, int64_t at, int64_t sec, int64_t nanosec) noexcept nogil
cdef void put_doubles(unsigned char* out, int64_t at, const double[::1] numbers, int64_t first,
                      int64_t count) noexcept nogil
cdef void put_pose7(unsigned char* out, int64_t at, const double[::1] pose,
                    double[::1] numbers) noexcept nogil
cdef void write_estimates(unsigned char* buffer, int64_t[:, ::1] slots, int64_t sec,
                          int64_t nanosec, const double[:, ::1] legs, const double[::1] pose,
                          const double[:, ::1] cols, const double[:, ::1] jac,
                          double[:, ::1] work, bint have_cols, int64_t rates_state,
                          const double[:, ::1] per_leg, double[:, ::1] est,
                          const double[:, ::1] track, const int64_t[::1] stamps,
                          double[::1] numbers) noexcept nogil
cdef void write_others(unsigned char* buffer, int64_t[:, ::1] slots, int64_t[::1] control,
                       int64_t sec, int64_t nanosec, const double[:, ::1] legs,
                       const double[::1] pose, const unsigned char[::1] keys,
                       const int64_t[::1] key_offsets, const int64_t[::1] marker_offsets,
                       double[::1] numbers, int64_t gnrmd_iterations,
                       int64_t simplified_iterations, int64_t factorizations, int64_t solve_ns,
                       double worst, double condition, double threshold,
                       int64_t how) noexcept nogil
