# cython: language_level=3
"""Declarations of the compiled cold start (see _cold_start.pyx)."""

from libc.stdint cimport int64_t

from ._kernel cimport KernelOut

cdef enum:
    SOURCE_NONE = -1
    SOURCE_NETWORK = 0
    SOURCE_CENTRE = 1
    NOT_RUN = -100


cdef struct ColdOut:
    # cold_cycle's result (cold_start.ColdStarts.cold_result reads the same fields)
    int64_t code
    double worst
    double total
    double condition
    int64_t gnrmd_iterations
    int64_t simplified_iterations
    int64_t factorizations
    int64_t source
    int64_t budget


cdef struct CycleOut:
    # one cycle: the warm cycle's result, then the cold start's (code NOT_RUN: none ran)
    KernelOut warm
    ColdOut cold


cdef bint network_guess(const double[::1] net, const double[::1] x, double[::1] out,
                        double[::1] scratch) noexcept nogil
cdef ColdOut cold_cycle(const double[:, ::1] legs, double[:, ::1] vectors,
                        const double[::1] settings, const double[::1] net,
                        const double[::1] given, const double[::1] start,
                        double[:, ::1] cols, double[:, ::1] jac, double[:, ::1] work,
                        double threshold, double tolerance, int64_t max_iterations,
                        int64_t gnrmd_iterations, int64_t simplified_iterations,
                        int64_t factorizations, bint warm_start) noexcept nogil
cdef ColdOut after_warm(const double[:, ::1] legs, double[:, ::1] vectors,
                        const double[::1] settings, const double[::1] values,
                        const int64_t[::1] order, const double[::1] net,
                        const double[::1] start, double[:, ::1] cols, double[:, ::1] jac,
                        double[:, ::1] work, double threshold, double tolerance,
                        int64_t max_iterations, int64_t warm_code, int64_t gnrmd_iterations,
                        int64_t simplified_iterations, int64_t factorizations,
                        bint warm_start) noexcept nogil
cdef CycleOut solve_cycle(const double[:, ::1] legs, double[:, ::1] vectors,
                          const double[::1] settings, const double[::1] values,
                          const int64_t[::1] order, const double[::1] net,
                          const double[::1] start, double[:, ::1] cols, double[:, ::1] jac,
                          double[:, ::1] work, bint cold_here, bint warm_start) noexcept nogil
cdef ColdOut not_run() noexcept nogil
cdef tuple cold_tuple(ColdOut out)
