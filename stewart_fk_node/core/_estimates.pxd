# cython: language_level=3
"""Declarations of the compiled estimator outputs (see _estimates.pyx)."""

from libc.stdint cimport int64_t

cdef enum:
    SOLVER_C = 0
    OWN_C = 1
    NO_C = -1
    HAVE_OWN = 0
    RENEWALS = 1
    TRACKED = 2

cdef int64_t serving_pinv(const double[:, ::1] legs, const double[::1] pose,
                          const double[:, ::1] cols, const double[:, ::1] jac, bint have_cols,
                          double[:, ::1] est, double[:, ::1] work) noexcept nogil
cdef void covariance(const double[:, ::1] cols, const double[::1] pose,
                     const double[::1] variances, double[:, ::1] scratch,
                     double[::1] out) noexcept nogil
cdef void twist_from_rates(const double[:, ::1] cols, const double[::1] pose,
                           const double[::1] rates, double[::1] out) noexcept nogil
cdef bint twist_from_poses(const double[::1] previous, const double[::1] current, double dt_s,
                           double[::1] out) noexcept nogil
cdef void track_push(double[:, ::1] track, int64_t[::1] stamps, const double[::1] pose,
                     int64_t stamp_ns) noexcept nogil
cdef double track_interval(const int64_t[::1] stamps) noexcept nogil
