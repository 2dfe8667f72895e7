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
The per-cycle arithmetic of the solvers, compiled: F(P), J(P), C = J+, the steps, the loop.

C code from this source when the package is built (nothing compiles at run time). The array
layouts and the codes are :mod:`.kernel`'s (it documents them and re-exports the Python
face); every function works on float64 arrays the caller preallocates, so a cycle allocates
nothing.
"""

from libc.math cimport cos, fabs, INFINITY, NAN, sin, sqrt
from libc.stdint cimport int64_t

# The branch guard's allowance beyond ratio x |J+ dL| (rad or m), see kernel.BRANCH_FLOOR.
cdef double BRANCH_FLOOR = 1e-5
# Smallest lambda of the GNRMD line search (eq. 14): 2^-30.
cdef double LAMBDA_MIN = 1.0 / 1073741824.0
# cond(J) above which J is singular (kernel.SINGULAR_CONDITION).
cdef double SINGULAR_CONDITION = 1e8
# A step of full_step() that was taken (not a kernel code).
cdef int64_t STEP_TAKEN = -1


def constants():
    """Return the codes, rows and entries as this module compiles them (kernel's names)."""
    return dict(
        CONVERGED=CONVERGED, MAX_ITERATIONS=MAX_ITERATIONS, SINGULAR=SINGULAR,
        NO_DESCENT=NO_DESCENT, DIVERGED=DIVERGED, OUTSIDE_WORKSPACE=OUTSIDE_WORKSPACE,
        BAD_INPUT=BAD_INPUT, INPUT_JUMP=INPUT_JUMP, BRANCH_JUMP=BRANCH_JUMP, NOT_WARM=NOT_WARM,
        RULE_NEWTON=RULE_NEWTON, RULE_DAMPED=RULE_DAMPED, RULE_TWO_STEP=RULE_TWO_STEP,
        MODEL=MODEL, MEASURED=MEASURED, F=F, POSE=POSE, LAST_STEP=LAST_STEP, LOW=LOW,
        HIGH=HIGH, OFFSET=OFFSET, STATE=STATE, SCRATCH=SCRATCH, VECTOR_ROWS=VECTOR_ROWS,
        HAVE_COLS=HAVE_COLS, CONDITION=CONDITION, HAVE_STEP=HAVE_STEP, HAVE_POSE=HAVE_POSE,
        THRESHOLD=THRESHOLD, TOLERANCE=TOLERANCE, BUDGET=BUDGET, RULE=RULE,
        RENEW_RATIO=RENEW_RATIO, C_AT_HANDOVER=C_AT_HANDOVER, JUMP_M=JUMP_M,
        GUARD_RATIO=GUARD_RATIO, PREDICTOR=PREDICTOR, SETTINGS=SETTINGS,
        BRANCH_FLOOR=BRANCH_FLOOR, LAMBDA_MIN=LAMBDA_MIN, SINGULAR_CONDITION=SINGULAR_CONDITION)


cdef tuple out_tuple(KernelOut out):
    return (out.code, out.worst, out.total, out.condition, out.gnrmd_iterations,
            out.simplified_iterations, out.factorizations)


cdef inline KernelOut make_out(int64_t code, double worst, double total, double condition,
                               int64_t gnrmd, int64_t simplified,
                               int64_t factorizations) noexcept nogil:
    cdef KernelOut out
    out.code = code
    out.worst = worst
    out.total = total
    out.condition = condition
    out.gnrmd_iterations = gnrmd
    out.simplified_iterations = simplified
    out.factorizations = factorizations
    return out


cdef Rotation rotation(const double* pose) noexcept nogil:
    """Eq. (2), R = Rz(q3) Ry(q2) Rx(q1): its 9 entries row by row, then cos, sin of q2, q3."""
    cdef Rotation rot
    cdef double c1 = cos(pose[0]), s1 = sin(pose[0])
    cdef double c2 = cos(pose[1]), s2 = sin(pose[1])
    cdef double c3 = cos(pose[2]), s3 = sin(pose[2])
    rot.r[0] = c2 * c3
    rot.r[1] = s1 * s2 * c3 - c1 * s3
    rot.r[2] = c1 * s2 * c3 + s1 * s3
    rot.r[3] = c2 * s3
    rot.r[4] = c1 * c3 + s1 * s2 * s3
    rot.r[5] = c1 * s2 * s3 - s1 * c3
    rot.r[6] = -s2
    rot.r[7] = s1 * c2
    rot.r[8] = c1 * c2
    rot.c2 = c2
    rot.s2 = s2
    rot.c3 = c3
    rot.s3 = s3
    return rot


cdef Quaternion quaternion(double roll, double pitch, double yaw) noexcept nogil:
    """(x, y, z, w) of eq. (2)'s R, as transforms.rpy_to_quaternion (REP 103)."""
    cdef double cr = cos(0.5 * roll), sr = sin(0.5 * roll)
    cdef double cp = cos(0.5 * pitch), sp = sin(0.5 * pitch)
    cdef double cy = cos(0.5 * yaw), sy = sin(0.5 * yaw)
    cdef Quaternion q
    q.x = sr * cp * cy - cr * sp * sy
    q.y = cr * sp * cy + sr * cp * sy
    q.z = cr * cp * sy - sr * sp * cy
    q.w = cr * cp * cy + sr * sp * sy
    return q


cdef double residual(const double* legs, Py_ssize_t n, const double* pose,
                     const double* measured, double* out, double* total) noexcept nogil:
    """
    Write F_i(P) = |R A_i + Q - B_i| - L0_i - L_iM into ``out`` (eqs. 3-4); return max |F|.

    ``total`` receives ||F||^2. Both are inf when any F_i is NaN or infinite, so a NaN never
    passes a ``worst < tol`` test.
    """
    cdef Rotation rot = rotation(pose)
    cdef const double* r = rot.r
    cdef const double* leg
    cdef double x = pose[3], y = pose[4], z = pose[5]
    cdef double worst = 0.0, acc = 0.0, ax, ay, az, vx, vy, vz, f
    cdef Py_ssize_t i
    for i in range(n):
        leg = legs + 7 * i
        ax = leg[0]
        ay = leg[1]
        az = leg[2]
        vx = r[0] * ax + r[1] * ay + r[2] * az + x - leg[3]
        vy = r[3] * ax + r[4] * ay + r[5] * az + y - leg[4]
        vz = r[6] * ax + r[7] * ay + r[8] * az + z - leg[5]
        f = sqrt(vx * vx + vy * vy + vz * vz) - leg[6] - measured[i]
        out[i] = f
        acc += f * f
        if fabs(f) > worst:
            worst = fabs(f)
    if not acc < INFINITY:
        total[0] = INFINITY
        return INFINITY
    total[0] = acc
    return worst


cdef void jacobian(const double* legs, Py_ssize_t n, const double* pose,
                   double* jac) noexcept nogil:
    """
    Write J(P) of eq. (8) into ``jac`` (n rows of 6): dF_i/dP.

    Row i: (R A_i) x u_i projected on the roll, pitch, yaw axes (E(q) of the Euler rates), then
    u_i, the unit vector of leg i.
    """
    cdef Rotation rot = rotation(pose)
    cdef const double* r = rot.r
    cdef const double* leg
    cdef double* row
    cdef double w1x = rot.c2 * rot.c3  # the roll axis Rz Ry e_x; pitch (-s3, c3, 0); yaw e_z
    cdef double w1y = rot.c2 * rot.s3
    cdef double ax, ay, az, px, py, pz, vx, vy, vz, norm, ux, uy, uz, mx, my, mz
    cdef Py_ssize_t i
    for i in range(n):
        leg = legs + 7 * i
        row = jac + 6 * i
        ax = leg[0]
        ay = leg[1]
        az = leg[2]
        px = r[0] * ax + r[1] * ay + r[2] * az
        py = r[3] * ax + r[4] * ay + r[5] * az
        pz = r[6] * ax + r[7] * ay + r[8] * az
        vx = px + pose[3] - leg[3]
        vy = py + pose[4] - leg[4]
        vz = pz + pose[5] - leg[5]
        norm = sqrt(vx * vx + vy * vy + vz * vz)
        ux = vx / norm
        uy = vy / norm
        uz = vz / norm
        mx = py * uz - pz * uy
        my = pz * ux - px * uz
        mz = px * uy - py * ux
        row[0] = mx * w1x + my * w1y - mz * rot.s2
        row[1] = my * rot.c3 - mx * rot.s3
        row[2] = mz
        row[3] = ux
        row[4] = uy
        row[5] = uz


cdef inline bint eliminate(double* work, Py_ssize_t width) noexcept nogil:
    """
    Gauss-Jordan elimination with partial pivoting on the 6 rows of [A | B] in ``work``.

    Rows of ``width``; leaves [I | A^-1 B]; False for a zero pivot (also NaN).
    """
    cdef Py_ssize_t k, r, c, pivot
    cdef double best, tmp, inv_pivot, factor
    cdef double* top
    cdef double* other
    for k in range(6):
        pivot = k
        best = fabs(work[k * width + k])
        for r in range(k + 1, 6):
            if fabs(work[r * width + k]) > best:
                best = fabs(work[r * width + k])
                pivot = r
        if not best > 0.0:  # also NaN
            return False
        top = work + k * width
        if pivot != k:
            other = work + pivot * width
            for c in range(width):
                tmp = top[c]
                top[c] = other[c]
                other[c] = tmp
        inv_pivot = 1.0 / top[k]
        for c in range(width):
            top[c] *= inv_pivot
        for r in range(6):
            if r != k:
                other = work + r * width
                factor = other[k]
                if factor != 0.0:
                    for c in range(width):
                        other[c] -= factor * top[c]
    return True


cdef double pseudoinverse(const double* legs, Py_ssize_t n, const double* pose, double* jac,
                          double* cols, double* work) noexcept nogil:
    """
    Write C = J+(P) into ``cols`` (n rows of 6: by columns); return cond(J) = ||J||_1 ||J+||_1.

    For n = 6, J+ = J^-1; for n > 6, J+ = (J^T J)^-1 J^T (full column rank), eq. (10). Solved
    by Gauss-Jordan elimination with partial pivoting on [A | B] in ``work`` (6 rows of
    6 + n). Returns inf (``cols`` undefined) for a zero pivot or a non-finite J.
    """
    jacobian(legs, n, pose, jac)
    cdef Py_ssize_t width = 6 + n, r, c, i, j, k
    cdef double acc, norm_jac = 0.0, norm_pinv = 0.0, value, condition
    # [A | B] = [J | I] for six legs, [J^T J | J^T] for more.
    for r in range(6 * width):
        work[r] = 0.0
    if n == 6:
        for r in range(6):
            for c in range(6):
                work[r * width + c] = jac[6 * r + c]
            work[r * width + 6 + r] = 1.0
    else:
        for r in range(6):
            for c in range(6):
                acc = 0.0
                for i in range(n):
                    acc += jac[6 * i + r] * jac[6 * i + c]
                work[r * width + c] = acc
            for i in range(n):
                work[r * width + 6 + i] = jac[6 * i + r]
    if not eliminate(work, width):
        return INFINITY
    for c in range(6):
        acc = 0.0
        for i in range(n):
            acc += fabs(jac[6 * i + c])
        if acc > norm_jac:
            norm_jac = acc
    for j in range(n):
        acc = 0.0
        for k in range(6):
            value = work[k * width + 6 + j]
            cols[6 * j + k] = value
            acc += fabs(value)
        if acc > norm_pinv:
            norm_pinv = acc
    condition = norm_jac * norm_pinv
    if not condition < INFINITY:
        return INFINITY
    return condition


cdef void take_step(const double* pose, const double* cols, Py_ssize_t n, const double* f,
                    double scale, double* out) noexcept nogil:
    """Write P - scale * C F into ``out``, eq. (13)/(16)."""
    cdef Py_ssize_t j, k
    cdef double fj
    cdef double step[6]
    for k in range(6):
        step[k] = pose[k]
    for j in range(n):
        fj = scale * f[j]
        for k in range(6):
            step[k] -= cols[6 * j + k] * fj
    for k in range(6):
        out[k] = step[k]


cdef void forget(double[:, ::1] vectors) noexcept nogil:
    """FKSolver.reset on the state rows: no P_pre, no C; the next cycle is a cold start."""
    cdef Py_ssize_t i
    vectors[STATE, HAVE_POSE] = 0.0
    for i in range(vectors.shape[1]):
        vectors[MODEL, i] = 0.0
    vectors[STATE, HAVE_COLS] = 0.0
    vectors[STATE, CONDITION] = NAN
    vectors[STATE, HAVE_STEP] = 0.0


cdef bint in_bounds(const double* pose, const double* low, const double* high) noexcept nogil:
    """Whether every coordinate lies in [low, high] (NaN is outside)."""
    cdef Py_ssize_t k
    for k in range(6):
        if not (low[k] <= pose[k] and pose[k] <= high[k]):
            return False
    return True


cdef inline int64_t full_step(const double* legs, Py_ssize_t n, const double* pose,
                              const double* measured, const double* f, double total,
                              const double* cols, int64_t rule, double* candidate,
                              double* middle, double* spare, double* new_worst,
                              double* new_total) noexcept nogil:
    """
    One full-Jacobian step from ``pose`` by ``rule`` into ``candidate`` (its F into ``spare``).

    Newton, eq. (10); two-step (third order) through ``middle``; damped (GNRMD), eq. (13)-(14):
    lambda halved from 1 until ``||F||^2`` drops below ``total``.

    :return: STEP_TAKEN, NO_DESCENT or DIVERGED; max |F| and ||F||^2 at ``candidate`` in
        ``new_worst`` and ``new_total``.
    """
    cdef double scale, ignored
    if rule == RULE_TWO_STEP:
        take_step(pose, cols, n, f, 1.0, middle)
        residual(legs, n, middle, measured, spare, &ignored)
        take_step(middle, cols, n, spare, 1.0, candidate)
    else:
        take_step(pose, cols, n, f, 1.0, candidate)
    new_worst[0] = residual(legs, n, candidate, measured, spare, new_total)
    if rule == RULE_DAMPED:
        scale = 1.0
        while not new_total[0] < total:  # eq. (14)
            scale *= 0.5
            if scale < LAMBDA_MIN:
                return NO_DESCENT
            take_step(pose, cols, n, f, scale, candidate)
            new_worst[0] = residual(legs, n, candidate, measured, spare, new_total)
    elif not new_total[0] < INFINITY:
        return DIVERGED
    return STEP_TAKEN


cdef inline void copy(const double* source, double* target, Py_ssize_t count) noexcept nogil:
    cdef Py_ssize_t k
    for k in range(count):
        target[k] = source[k]


cdef KernelOut iterate(const double* legs, Py_ssize_t n, double* pose, const double* measured,
                       double* f, double worst, double total, double* cols, double* state,
                       double threshold, double tolerance, int64_t budget, int64_t rule,
                       double renew_ratio, bint c_at_handover, double* jac, double* work,
                       double* scratch, Py_ssize_t width) noexcept nogil:
    """
    Iterate from ``pose`` (where F = ``f``) until converged or a failure; update in place.

    Full-Jacobian steps by ``rule`` while max |F| >= ``threshold``, simplified Newton with the
    fixed C in ``cols`` below it (see the stopping tests in :mod:`.solvers`). ``state`` is the
    STATE row: HAVE_COLS and CONDITION are read and written. ``scratch``: rows of ``width``,
    0-2 the candidate pose, the middle pose, the spare F. ``pose`` and ``f`` end as the last
    iterate and its F.
    """
    cdef double* candidate = scratch
    cdef double* middle = scratch + width
    cdef double* spare = scratch + 2 * width
    cdef bint have_cols = state[HAVE_COLS] != 0.0
    cdef double condition = state[CONDITION]
    cdef int64_t gnrmd = 0, simplified = 0, factorizations = 0, code
    cdef bint c_at_pose = False     # cols == J+(pose)
    cdef bint after_gnrmd = False   # the last step was a full-Jacobian one
    cdef bint force_damped = False  # a full simplified step failed the monitor: damp
    cdef bint full
    cdef double renew_total = renew_ratio * renew_ratio, new_worst = 0.0, new_total = 0.0
    while True:
        if worst < tolerance:  # eq. (19)
            code = CONVERGED
            break
        if gnrmd + simplified >= budget:  # eq. (20)
            code = MAX_ITERATIONS
            break
        full = worst >= threshold or force_damped
        if not c_at_pose and (full or not have_cols or (after_gnrmd and c_at_handover)):
            condition = pseudoinverse(legs, n, pose, jac, cols, work)  # eq. (10), (17)
            factorizations += 1
            if not condition <= SINGULAR_CONDITION:
                have_cols = False
                code = SINGULAR
                break
            have_cols = True
            c_at_pose = True
        if full:
            code = full_step(legs, n, pose, measured, f, total, cols,
                             RULE_DAMPED if force_damped else rule, candidate, middle, spare,
                             &new_worst, &new_total)
            if code != STEP_TAKEN:
                break
            force_damped = False
            gnrmd += 1
            after_gnrmd = True
        else:
            take_step(pose, cols, n, f, 1.0, candidate)  # eq. (16)
            new_worst = residual(legs, n, candidate, measured, spare, &new_total)
            simplified += 1
            after_gnrmd = False
            if not new_total < total:  # the monitor, eq. (18)
                # Renew C at P_k and step again; if C was J+(P_k) already, damp instead.
                if c_at_pose:
                    force_damped = True
                else:
                    have_cols = False
                continue
            if new_total > renew_total * total and not c_at_pose:
                have_cols = False  # C has gone stale: renew it at the new pose if needed
        copy(candidate, pose, 6)
        copy(spare, f, n)
        worst = new_worst
        total = new_total
        c_at_pose = False
    state[HAVE_COLS] = 1.0 if have_cols else 0.0
    state[CONDITION] = condition
    return make_out(code, worst, total, condition, gnrmd, simplified, factorizations)


cdef inline bint branch_jump(const double* pose, const double* previous, const double* cols,
                             Py_ssize_t n, const double* f0, double ratio) noexcept nogil:
    """
    Tell whether |P - P_pre| > ratio |J+ dL| + BRANCH_FLOOR (2-norms): the guard.

    ``f0`` = f(P_pre) - L_M, so -C f0 is the pose change the input change explains to first
    order (the first simplified step, eq. 16). A converged pose much farther away is another
    assembly mode the iteration wandered into.
    """
    cdef double moved = 0.0, explained = 0.0, predicted, delta, limit
    cdef Py_ssize_t j, k
    for k in range(6):
        predicted = 0.0
        for j in range(n):
            predicted -= cols[6 * j + k] * f0[j]
        explained += predicted * predicted
        delta = pose[k] - previous[k]
        moved += delta * delta
    limit = ratio * sqrt(explained) + BRANCH_FLOOR
    return moved > limit * limit


cdef bint deviation(const double* legs, Py_ssize_t n, const double* values,
                    const int64_t* order, const double* offset, const double* model,
                    double* measured, double* f, double* worst, double* total) noexcept nogil:
    """
    Eq. (21): L_M from the inputs into ``measured``, F = f(P_pre) - L_M into ``f``.

    :return: whether the inputs can be solved (max |F| and ||F||^2 in ``worst``, ``total``);
        not for a leg index out of range, a NaN or infinite value, or a leg length
        L0 + L <= 0.
    """
    cdef Py_ssize_t i
    cdef int64_t k
    cdef double displacement, value, top = 0.0, acc = 0.0
    worst[0] = INFINITY
    total[0] = INFINITY
    for i in range(n):
        k = order[i]
        if k < 0 or k >= n:
            return False
        displacement = values[k] - offset[i]
        measured[i] = displacement
        if not displacement + legs[7 * i + 6] > 0.0:
            return False
        value = model[i] - displacement
        f[i] = value
        acc += value * value
        if fabs(value) > top:
            top = fabs(value)
    if not acc < INFINITY:  # an infinite value, or squares that overflow
        return False
    worst[0] = top
    total[0] = acc
    return True


cdef KernelOut warm_cycle(const double[:, ::1] legs, double[:, ::1] vectors,
                          const double[::1] settings, const double[::1] values,
                          const int64_t[::1] order, double[:, ::1] cols, double[:, ::1] jac,
                          double[:, ::1] work) noexcept nogil:
    """
    One warm cycle of the deviation-driven solver from P_pre, eqs. (21)-(22).

    The inputs in the caller's order (``values[order[i]]`` is leg i's, less ``OFFSET``) become
    L_M, and the deviation of the carried model f(P_pre) from it (and the input checks) comes
    in the same pass; with ``PREDICTOR``, the start moves to P_pre + ``LAST_STEP`` when F is
    smaller there; then :func:`iterate` from the start (eq. 22 decides on its deviation), the
    workspace test and the branch guard.

    Code NOT_WARM (nothing read or changed) without ``HAVE_POSE``, BAD_INPUT for a NaN, an
    infinite value, a leg length L0 + L <= 0 or values of the wrong count and INPUT_JUMP
    (nothing solved for either), OUTSIDE_WORKSPACE for a converged pose outside [low, high],
    BRANCH_JUMP when the guard rejects it.
    """
    cdef Py_ssize_t n = legs.shape[0], w = vectors.shape[1], i, k
    cdef double* v = &vectors[0, 0]
    cdef const double* leg = &legs[0, 0]
    cdef double* pose = v + POSE * w
    cdef double* f = v + F * w
    cdef double* measured = v + MEASURED * w
    cdef double* state = v + STATE * w
    cdef double* scratch = v + SCRATCH * w
    cdef double condition = state[CONDITION], worst, total, jump_m, start_total, start_worst
    cdef KernelOut out
    if state[HAVE_POSE] == 0.0:
        return make_out(NOT_WARM, INFINITY, INFINITY, condition, 0, 0, 0)
    if values.shape[0] != n:
        return make_out(BAD_INPUT, INFINITY, INFINITY, condition, 0, 0, 0)
    if not deviation(leg, n, &values[0], &order[0], v + OFFSET * w, v + MODEL * w, measured,
                     f, &worst, &total):
        return make_out(BAD_INPUT, INFINITY, INFINITY, condition, 0, 0, 0)
    jump_m = settings[JUMP_M]
    if jump_m > 0.0 and worst > jump_m:
        return make_out(INPUT_JUMP, worst, total, condition, 0, 0, 0)
    copy(f, scratch + 3 * w, n)  # F at P_pre and P_pre, for the branch guard
    copy(pose, scratch + 4 * w, 6)
    if settings[PREDICTOR] != 0.0 and state[HAVE_STEP] != 0.0:
        # The predictor: start at P_pre + LAST_STEP when F is smaller there.
        for k in range(6):
            scratch[k] = pose[k] + v[LAST_STEP * w + k]
        start_worst = residual(leg, n, scratch, measured, scratch + 2 * w, &start_total)
        if start_total < total:
            copy(scratch, pose, 6)
            copy(scratch + 2 * w, f, n)
            worst = start_worst
            total = start_total
    out = iterate(leg, n, pose, measured, f, worst, total, &cols[0, 0], state,
                  settings[THRESHOLD], settings[TOLERANCE], <int64_t>settings[BUDGET],
                  <int64_t>settings[RULE], settings[RENEW_RATIO], settings[C_AT_HANDOVER] != 0.0,
                  &jac[0, 0], &work[0, 0], scratch, w)
    if out.code == CONVERGED:
        out.code = accept(leg, n, v, w, settings, &cols[0, 0])
    return out


cdef inline int64_t accept(const double* legs, Py_ssize_t n, double* v, Py_ssize_t w,
                           const double[::1] settings, const double* cols) noexcept nogil:
    """
    Test a converged warm pose: the workspace bounds, then the branch guard; carry it on.

    On success ``MODEL`` becomes f(P) and ``LAST_STEP`` P - P_pre (P_pre and F at P_pre are
    scratch rows 4 and 3). Return CONVERGED, OUTSIDE_WORKSPACE or BRANCH_JUMP.
    """
    cdef Py_ssize_t i, k
    cdef double guard_ratio = settings[GUARD_RATIO]
    cdef double* pose = v + POSE * w
    cdef double* previous = v + (SCRATCH + 4) * w
    if not in_bounds(pose, v + LOW * w, v + HIGH * w):
        return OUTSIDE_WORKSPACE
    if guard_ratio > 0.0 and branch_jump(pose, previous, cols, n, v + (SCRATCH + 3) * w,
                                         guard_ratio):
        return BRANCH_JUMP
    for i in range(n):
        v[MODEL * w + i] = v[MEASURED * w + i] + v[F * w + i]
    for k in range(6):
        v[LAST_STEP * w + k] = pose[k] - previous[k]
    v[STATE * w + HAVE_STEP] = 1.0
    return CONVERGED


# -- Python face: the same functions on arrays (tests, the engine's Python loop) --

def py_residual(const double[:, ::1] legs, const double[::1] pose, const double[::1] measured,
                double[::1] out):
    """F(P) into ``out`` (eqs. 3-4); return (max |F|, ||F||^2)."""
    cdef double total
    cdef Py_ssize_t n = legs.shape[0]
    if pose.shape[0] < 6 or measured.shape[0] < n or out.shape[0] < n:
        raise ValueError('residual: pose needs 6 values, measured and out n')
    cdef double worst = residual(&legs[0, 0], n, &pose[0], &measured[0], &out[0], &total)
    return worst, total


def py_jacobian(const double[:, ::1] legs, const double[::1] pose, double[:, ::1] jac):
    """J(P) of eq. (8) into ``jac`` (n, 6)."""
    if legs.shape[1] != 7 or jac.shape[0] != legs.shape[0] or jac.shape[1] != 6 \
            or pose.shape[0] < 6:  # the C code reads them unchecked
        raise ValueError('jacobian: legs must be (n, 7), jac (n, 6), pose 6 values')
    jacobian(&legs[0, 0], legs.shape[0], &pose[0], &jac[0, 0])


def py_branch_jump(const double[::1] pose, const double[::1] previous,
                   const double[:, ::1] cols, const double[::1] f0, double ratio):
    """The branch guard: whether |P - P_pre| > ratio |J+ dL| + BRANCH_FLOOR."""
    if cols.shape[1] != 6 or f0.shape[0] < cols.shape[0]:
        raise ValueError('branch_jump: cols (n, 6) and f0 n values')
    return branch_jump(&pose[0], &previous[0], &cols[0, 0], cols.shape[0], &f0[0], ratio)


def py_quaternion(double roll, double pitch, double yaw):
    """(x, y, z, w) of eq. (2)'s R."""
    cdef Quaternion q = quaternion(roll, pitch, yaw)
    return q.x, q.y, q.z, q.w
