# cython: language_level=3
"""Declarations of the compiled kernel (see _kernel.pyx) for the other compiled modules."""

from libc.stdint cimport int64_t

# Status codes, as core/kernel.py names them (a test holds the two equal).
cdef enum:
    CONVERGED = 0
    MAX_ITERATIONS = 1
    SINGULAR = 2
    NO_DESCENT = 3
    DIVERGED = 4
    OUTSIDE_WORKSPACE = 5
    BAD_INPUT = 6
    INPUT_JUMP = 7
    BRANCH_JUMP = 8
    NOT_WARM = 9
    RULE_NEWTON = 0
    RULE_DAMPED = 1
    RULE_TWO_STEP = 2
    # rows of ``vectors``
    MODEL = 0
    MEASURED = 1
    F = 2
    POSE = 3
    LAST_STEP = 4
    LOW = 5
    HIGH = 6
    OFFSET = 7
    STATE = 8
    SCRATCH = 9
    VECTOR_ROWS = 14
    # STATE row columns
    HAVE_COLS = 0
    CONDITION = 1
    HAVE_STEP = 2
    HAVE_POSE = 3
    # settings entries
    THRESHOLD = 0
    TOLERANCE = 1
    BUDGET = 2
    RULE = 3
    RENEW_RATIO = 4
    C_AT_HANDOVER = 5
    JUMP_M = 6
    GUARD_RATIO = 7
    PREDICTOR = 8
    SETTINGS = 9


cdef struct KernelOut:
    # what iterate() and warm_cycle() return (kernel.KernelResult names the same fields)
    int64_t code
    double worst
    double total
    double condition
    int64_t gnrmd_iterations
    int64_t simplified_iterations
    int64_t factorizations


cdef struct Rotation:
    # eq. (2)'s R row by row, then cos, sin of pitch and yaw
    double r[9]
    double c2, s2, c3, s3


cdef struct Quaternion:
    double x, y, z, w


# Pointer arrays, row by row: legs n rows of 7, jac and cols n rows of 6, work 6 rows of 6 + n.
cdef Rotation rotation(const double* pose) noexcept nogil
cdef Quaternion quaternion(double roll, double pitch, double yaw) noexcept nogil
cdef double residual(const double* legs, Py_ssize_t n, const double* pose,
                     const double* measured, double* out, double* total) noexcept nogil
cdef void jacobian(const double* legs, Py_ssize_t n, const double* pose,
                   double* jac) noexcept nogil
cdef double pseudoinverse(const double* legs, Py_ssize_t n, const double* pose, double* jac,
                          double* cols, double* work) noexcept nogil
cdef void take_step(const double* pose, const double* cols, Py_ssize_t n, const double* f,
                    double scale, double* out) noexcept nogil
cdef void forget(double[:, ::1] vectors) noexcept nogil
cdef bint in_bounds(const double* pose, const double* low, const double* high) noexcept nogil
cdef KernelOut iterate(const double* legs, Py_ssize_t n, double* pose, const double* measured,
                       double* f, double worst, double total, double* cols, double* state,
                       double threshold, double tolerance, int64_t budget, int64_t rule,
                       double renew_ratio, bint c_at_handover, double* jac, double* work,
                       double* scratch, Py_ssize_t width) noexcept nogil
cdef bint deviation(const double* legs, Py_ssize_t n, const double* values,
                    const int64_t* order, const double* offset, const double* model,
                    double* measured, double* f, double* worst, double* total) noexcept nogil
cdef KernelOut warm_cycle(const double[:, ::1] legs, double[:, ::1] vectors,
                          const double[::1] settings, const double[::1] values,
                          const int64_t[::1] order, double[:, ::1] cols, double[:, ::1] jac,
                          double[:, ::1] work) noexcept nogil
cdef tuple out_tuple(KernelOut out)
