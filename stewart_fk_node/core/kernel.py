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
The per-cycle arithmetic of the solvers: F(P), J(P), C = J+, the step and the iteration loop.

Compiled with numba (machine code from this Python source, no second copy in another
language): at six legs a warm cycle is a few hundred floating-point operations, which plain
CPython spends ~15 us on and numpy's per-call overhead makes worse. Every function works on
float64 arrays the caller preallocates, so a cycle allocates nothing.

Array layouts:

- ``legs`` (n, 7): platform point A_i (x, y, z in {U}), base point B_i (x, y, z in {L}), home
  length L0_i, m;
- ``pose`` (6,): roll, pitch, yaw (rad), x, y, z (m);
- ``cols`` (n, 6): C = J+ stored by columns, ``cols[j]`` = column j (the weights of F_j);
- ``work`` (6, 6 + n): Gauss-Jordan scratch; ``jac`` (n, 6) the Jacobian rows;
- ``vectors`` (:data:`VECTOR_ROWS`, max(6, n)) and ``settings`` (:data:`SETTINGS`,): the
  state and options of :func:`warm_cycle`, one row or entry each (named below).

Compiled once per installation: ``cache=True`` keeps the machine code beside this file (or in
numba's user cache dir when that is read-only), eager signatures compile at import, never in
the first cycle.
"""

import math
from typing import NamedTuple

from numba import njit
import numpy as np

from .transforms import rpy_to_quaternion

# Status codes of iterate(), mapped to solvers.Status by the caller.
CONVERGED = 0
MAX_ITERATIONS = 1
SINGULAR = 2
NO_DESCENT = 3
DIVERGED = 4
# More codes of warm_cycle(): a converged pose outside the bounds, bad input, an input change
# above the jump threshold (not solved), a pose change the input change cannot explain.
OUTSIDE_WORKSPACE = 5
BAD_INPUT = 6
INPUT_JUMP = 7
BRANCH_JUMP = 8
NOT_WARM = 9  # no P_pre (first cycle, or after a failure): nothing done, solve cold

# The branch guard's allowance beyond ratio x |J+ dL| (rad or m): below it a pose change is
# solver noise; other assembly modes lie a platform's size away.
BRANCH_FLOOR = 1e-5

# Step rules of iterate(), mapped from solvers.StepRule.
RULE_NEWTON = 0
RULE_DAMPED = 1
RULE_TWO_STEP = 2

# Smallest lambda tried by the GNRMD line search (eq. 14) before giving up: 2^-30.
LAMBDA_MIN = 2.0 ** -30
# A Jacobian with a larger condition number ||J||_1 ||J+||_1 is singular: at the default
# tolerance (1e-8 m) the pose would be uncertain to O(1).
SINGULAR_CONDITION = 1e8

# Rows of the ``vectors`` array of :func:`warm_cycle` (n or 6 columns used of max(6, n)).
MODEL = 0        # f(P_pre): the displacements at the carried pose (n)
MEASURED = 1     # L_M, this cycle's displacements in leg order (n)
F = 2            # F at the pose (n)
POSE = 3         # the pose (6): P_pre in, P out
LAST_STEP = 4    # P - P_pre of the last warm cycle, for the predictor (6)
LOW = 5          # workspace bounds with their slack (6)
HIGH = 6
OFFSET = 7       # subtracted from the inputs: 0, or L0 for absolute leg lengths (n)
STATE = 8        # carried flags: columns HAVE_COLS, CONDITION, HAVE_STEP, HAVE_POSE
SCRATCH = 9      # 5 rows: iterate's 3, F at P_pre, P_pre
VECTOR_ROWS = SCRATCH + 5
HAVE_COLS = 0    # 1.0 when ``cols`` holds a C (STATE row columns)
CONDITION = 1    # cond(J) where C was factorized
HAVE_STEP = 2    # 1.0 when LAST_STEP is valid
HAVE_POSE = 3    # 1.0 when POSE holds P_pre and MODEL f(P_pre): a warm cycle may run
# Entries of the ``settings`` array of warm_cycle (integers and flags stored as floats).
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

_INF = math.inf

_A1 = 'float64[::1]'
_A2 = 'float64[:, ::1]'


@njit(f'UniTuple(float64, 13)({_A1})', cache=True, nogil=True, inline='always')
def _rotation(pose):
    """Eq. (2), R = Rz(q3) Ry(q2) Rx(q1): its 9 entries row by row, then cos, sin of q2, q3."""
    c1 = math.cos(pose[0])
    s1 = math.sin(pose[0])
    c2 = math.cos(pose[1])
    s2 = math.sin(pose[1])
    c3 = math.cos(pose[2])
    s3 = math.sin(pose[2])
    return (c2 * c3, s1 * s2 * c3 - c1 * s3, c1 * s2 * c3 + s1 * s3,
            c2 * s3, c1 * c3 + s1 * s2 * s3, c1 * s2 * s3 - s1 * c3,
            -s2, s1 * c2, c1 * c2, c2, s2, c3, s3)


# The quaternion of eq. (2) compiled from transforms' source, for compiled callers.
quaternion = njit('UniTuple(float64, 4)(float64, float64, float64)', cache=True,
                  nogil=True)(rpy_to_quaternion)


@njit(f'UniTuple(float64, 2)({_A2}, {_A1}, {_A1}, {_A1})', cache=True, nogil=True)
def residual(legs, pose, measured, out):
    """
    Write F_i(P) = |R A_i + Q - B_i| - L0_i - L_iM into ``out`` (eqs. 3-4); (max |F|, ||F||^2).

    Both are inf when any F_i is NaN or infinite, so a NaN never passes a ``worst < tol`` test.
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22, _, _, _, _ = _rotation(pose)
    x = pose[3]
    y = pose[4]
    z = pose[5]
    worst = 0.0
    total = 0.0
    for i in range(legs.shape[0]):
        ax = legs[i, 0]
        ay = legs[i, 1]
        az = legs[i, 2]
        vx = r00 * ax + r01 * ay + r02 * az + x - legs[i, 3]
        vy = r10 * ax + r11 * ay + r12 * az + y - legs[i, 4]
        vz = r20 * ax + r21 * ay + r22 * az + z - legs[i, 5]
        f = math.sqrt(vx * vx + vy * vy + vz * vz) - legs[i, 6] - measured[i]
        out[i] = f
        total += f * f
        if abs(f) > worst:
            worst = abs(f)
    if not total < _INF:
        return _INF, _INF
    return worst, total


@njit(f'void({_A2}, {_A1}, {_A2})', cache=True, nogil=True)
def jacobian(legs, pose, jac):
    """
    Write J(P) of eq. (8) into ``jac`` (n, 6): dF_i/dP.

    Row i: (R A_i) x u_i projected on the roll, pitch, yaw axes (E(q) of the Euler rates), then
    u_i, the unit vector of leg i.
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22, c2, s2, c3, s3 = _rotation(pose)
    w1x = c2 * c3  # the roll axis Rz Ry e_x; pitch axis (-s3, c3, 0); yaw axis e_z
    w1y = c2 * s3
    for i in range(legs.shape[0]):
        ax = legs[i, 0]
        ay = legs[i, 1]
        az = legs[i, 2]
        px = r00 * ax + r01 * ay + r02 * az
        py = r10 * ax + r11 * ay + r12 * az
        pz = r20 * ax + r21 * ay + r22 * az
        vx = px + pose[3] - legs[i, 3]
        vy = py + pose[4] - legs[i, 4]
        vz = pz + pose[5] - legs[i, 5]
        norm = math.sqrt(vx * vx + vy * vy + vz * vz)
        ux = vx / norm
        uy = vy / norm
        uz = vz / norm
        mx = py * uz - pz * uy
        my = pz * ux - px * uz
        mz = px * uy - py * ux
        jac[i, 0] = mx * w1x + my * w1y - mz * s2
        jac[i, 1] = my * c3 - mx * s3
        jac[i, 2] = mz
        jac[i, 3] = ux
        jac[i, 4] = uy
        jac[i, 5] = uz


@njit(f'boolean({_A2}, int64)', cache=True, nogil=True, inline='always')
def _eliminate(work, width):
    """
    Gauss-Jordan elimination with partial pivoting on the 6 rows of [A | B] in ``work``.

    Leaves [I | A^-1 B] in ``work``; False for a zero pivot (also NaN).
    """
    for k in range(6):
        pivot = k
        best = abs(work[k, k])
        for r in range(k + 1, 6):
            if abs(work[r, k]) > best:
                best = abs(work[r, k])
                pivot = r
        if not best > 0.0:  # also NaN
            return False
        if pivot != k:
            for c in range(width):
                tmp = work[k, c]
                work[k, c] = work[pivot, c]
                work[pivot, c] = tmp
        inv_pivot = 1.0 / work[k, k]
        for c in range(width):
            work[k, c] *= inv_pivot
        for r in range(6):
            if r != k:
                factor = work[r, k]
                if factor != 0.0:
                    for c in range(width):
                        work[r, c] -= factor * work[k, c]
    return True


@njit(f'float64({_A2}, {_A1}, {_A2}, {_A2}, {_A2})', cache=True, nogil=True)
def pseudoinverse(legs, pose, jac, cols, work):
    """
    Write C = J+(P) into ``cols`` (by columns); return cond(J) = ||J||_1 ||J+||_1.

    For n = 6, J+ = J^-1; for n > 6, J+ = (J^T J)^-1 J^T (full column rank), eq. (10). Solved
    by Gauss-Jordan elimination with partial pivoting on [A | B] in ``work``. Returns inf
    (``cols`` undefined) for a zero pivot or a non-finite J; the caller treats a condition
    above :data:`SINGULAR_CONDITION` as singular.
    """
    jacobian(legs, pose, jac)
    n = legs.shape[0]
    # [A | B] = [J | I] for six legs, [J^T J | J^T] for more.
    for r in range(6):
        for c in range(6 + n):
            work[r, c] = 0.0
    if n == 6:
        for r in range(6):
            for c in range(6):
                work[r, c] = jac[r, c]
            work[r, 6 + r] = 1.0
    else:
        for r in range(6):
            for c in range(6):
                acc = 0.0
                for i in range(n):
                    acc += jac[i, r] * jac[i, c]
                work[r, c] = acc
            for i in range(n):
                work[r, 6 + i] = jac[i, r]
    # Six legs: the row length as a constant, so the compiler unrolls the row operations.
    if not (_eliminate(work, 12) if n == 6 else _eliminate(work, 6 + n)):
        return _INF
    norm_jac = 0.0
    for c in range(6):
        acc = 0.0
        for i in range(n):
            acc += abs(jac[i, c])
        norm_jac = max(norm_jac, acc)
    norm_pinv = 0.0
    for j in range(n):
        acc = 0.0
        for k in range(6):
            value = work[k, 6 + j]
            cols[j, k] = value
            acc += abs(value)
        norm_pinv = max(norm_pinv, acc)
    condition = norm_jac * norm_pinv
    if not condition < _INF:
        return _INF
    return condition


@njit(f'void({_A1}, {_A2}, {_A1}, float64, {_A1})', cache=True, nogil=True)
def step(pose, cols, f, scale, out):
    """Write P - scale * C F into ``out``, eq. (13)/(16)."""
    for k in range(6):
        out[k] = pose[k]
    for j in range(cols.shape[0]):
        fj = scale * f[j]
        for k in range(6):
            out[k] -= cols[j, k] * fj


@njit(f'void({_A2})', cache=True, nogil=True, inline='always')
def forget(vectors):
    """FKSolver.reset on the state rows: no P_pre, no C; the next cycle is a cold start."""
    state = vectors[STATE]
    state[HAVE_POSE] = 0.0
    vectors[MODEL, :] = 0.0
    state[HAVE_COLS] = 0.0
    state[CONDITION] = math.nan
    state[HAVE_STEP] = 0.0


@njit(f'boolean({_A1}, {_A1}, {_A1})', cache=True, nogil=True)
def in_bounds(pose, low, high):
    """Whether every coordinate lies in [low, high] (NaN is outside)."""
    for k in range(6):
        if not low[k] <= pose[k] <= high[k]:
            return False
    return True


# A step of _full_step() that was taken (not a kernel code).
_STEP_TAKEN = -1

# The values every iteration entry point returns, in this order (solvers.KernelResult names
# them): (code, worst = max |F_i|, total = ||F||^2, condition, gnrmd_iterations,
# simplified_iterations, factorizations).
_RESULT = 'Tuple((int64, float64, float64, float64, int64, int64, int64))'


@njit(f'Tuple((int64, float64, float64))({_A2}, {_A1}, {_A1}, {_A1}, float64, {_A2}, int64, '
      f'{_A1}, {_A1}, {_A1})', cache=True, nogil=True, inline='always')
def _full_step(legs, pose, measured, f, total, cols, rule, candidate, middle, spare):
    """
    One full-Jacobian step from ``pose`` by ``rule`` into ``candidate`` (its F into ``spare``).

    Newton, eq. (10); two-step (third order) through ``middle``; damped (GNRMD), eq. (13)-(14):
    lambda halved from 1 until ``||F||^2`` drops below ``total``.

    :return: (_STEP_TAKEN or NO_DESCENT or DIVERGED, max |F|, ||F||^2 at ``candidate``).
    """
    if rule == RULE_TWO_STEP:
        step(pose, cols, f, 1.0, middle)
        residual(legs, middle, measured, spare)
        step(middle, cols, spare, 1.0, candidate)
    else:
        step(pose, cols, f, 1.0, candidate)
    new_worst, new_total = residual(legs, candidate, measured, spare)
    if rule == RULE_DAMPED:
        scale = 1.0
        while not new_total < total:  # eq. (14)
            scale *= 0.5
            if scale < LAMBDA_MIN:
                return NO_DESCENT, new_worst, new_total
            step(pose, cols, f, scale, candidate)
            new_worst, new_total = residual(legs, candidate, measured, spare)
    elif not new_total < _INF:
        return DIVERGED, new_worst, new_total
    return _STEP_TAKEN, new_worst, new_total


@njit(f'{_RESULT}({_A2}, {_A1}, {_A1}, {_A1}, float64, float64, {_A2}, {_A1}, float64, '
      f'float64, int64, int64, float64, boolean, {_A2}, {_A2}, {_A2})', cache=True, nogil=True)
def iterate(legs, pose, measured, f, worst, total, cols, state, threshold, tolerance, budget,
            rule, renew_ratio, c_at_handover, jac, work, scratch):
    """
    Iterate from ``pose`` (where F = ``f``) until converged or a failure; update in place.

    Full-Jacobian steps by ``rule`` while max |F| >= ``threshold``, simplified Newton with the
    fixed C in ``cols`` below it (see the stopping tests in :mod:`.solvers`). ``state`` is the
    STATE row: HAVE_COLS and CONDITION are read and written. ``scratch`` rows 0-2 (of
    max(6, n)): candidate pose, middle pose, spare F.

    :return: the result tuple (see ``_RESULT``); ``pose`` and ``f`` hold the last iterate and
        its F.
    """
    n = legs.shape[0]
    candidate = scratch[0, :6]
    middle = scratch[1, :6]
    spare = scratch[2, :n]
    have_cols = state[HAVE_COLS] != 0.0
    condition = state[CONDITION]
    gnrmd_iterations = 0
    simplified_iterations = 0
    factorizations = 0
    c_at_pose = False     # cols == J+(pose)
    after_gnrmd = False   # the last step was a full-Jacobian one: C = J+(P_eps) if asked
    force_damped = False  # a full simplified step failed the monitor: take a damped one
    renew_total = renew_ratio * renew_ratio
    while True:
        if worst < tolerance:  # eq. (19)
            code = CONVERGED
            break
        if gnrmd_iterations + simplified_iterations >= budget:  # eq. (20)
            code = MAX_ITERATIONS
            break
        full = worst >= threshold or force_damped
        if not c_at_pose and (full or not have_cols or (after_gnrmd and c_at_handover)):
            condition = pseudoinverse(legs, pose, jac, cols, work)  # eq. (10), (17)
            factorizations += 1
            if not condition <= SINGULAR_CONDITION:
                have_cols = False
                code = SINGULAR
                break
            have_cols = True
            c_at_pose = True
        if full:
            code, new_worst, new_total = _full_step(
                legs, pose, measured, f, total, cols, RULE_DAMPED if force_damped else rule,
                candidate, middle, spare)
            if code != _STEP_TAKEN:
                break
            force_damped = False
            gnrmd_iterations += 1
            after_gnrmd = True
        else:
            step(pose, cols, f, 1.0, candidate)  # eq. (16)
            new_worst, new_total = residual(legs, candidate, measured, spare)
            simplified_iterations += 1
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
        pose[:] = candidate
        f[:] = spare
        worst = new_worst
        total = new_total
        c_at_pose = False
    state[HAVE_COLS] = 1.0 if have_cols else 0.0
    state[CONDITION] = condition
    return (code, worst, total, condition, gnrmd_iterations, simplified_iterations, factorizations)


@njit(f'boolean({_A1}, {_A1}, {_A2}, {_A1}, float64)', cache=True, nogil=True)
def branch_jump(pose, previous, cols, f0, ratio):
    """
    Tell whether |P - P_pre| > ratio |J+ dL| + :data:`BRANCH_FLOOR` (2-norms): the guard.

    ``f0`` = f(P_pre) - L_M, so -C f0 is the pose change the input change explains to first
    order (the first simplified step, eq. 16). A converged pose much farther away is another
    assembly mode the iteration wandered into.
    """
    moved = 0.0
    explained = 0.0
    for k in range(6):
        predicted = 0.0
        for j in range(cols.shape[0]):
            predicted -= cols[j, k] * f0[j]
        explained += predicted * predicted
        delta = pose[k] - previous[k]
        moved += delta * delta
    limit = ratio * math.sqrt(explained) + BRANCH_FLOOR
    return moved > limit * limit


@njit(f'Tuple((boolean, float64, float64))({_A2}, {_A1}, int64[::1], {_A1}, {_A1}, {_A1}, '
      f'{_A1})', cache=True, nogil=True, inline='always')
def _deviation(legs, values, order, offset, model, measured, f):
    """
    Eq. (21): L_M from the inputs into ``measured``, F = f(P_pre) - L_M into ``f``.

    :return: (whether the inputs can be solved, max |F|, ||F||^2); not for a leg index out of
        range, a NaN or infinite value, or a leg length L0 + L <= 0.
    """
    n = legs.shape[0]
    worst = 0.0
    total = 0.0
    for i in range(n):
        k = order[i]
        if k < 0 or k >= n:
            return False, _INF, _INF
        displacement = values[k] - offset[i]
        measured[i] = displacement
        if not displacement + legs[i, 6] > 0.0:
            return False, _INF, _INF
        value = model[i] - displacement
        f[i] = value
        total += value * value
        if abs(value) > worst:
            worst = abs(value)
    if not total < _INF:  # an infinite value, or squares that overflow
        return False, _INF, _INF
    return True, worst, total


@njit(f'Tuple((float64, float64))({_A2}, {_A1}, {_A1}, {_A1}, {_A1}, float64, float64, {_A1}, '
      f'{_A1})', cache=True, nogil=True, inline='always')
def _predict(legs, pose, last_step, measured, f, worst, total, start, spare):
    """
    Move ``pose`` to P_pre + ``last_step`` (the predictor) when F is smaller there.

    :return: max |F| and ||F||^2 at the start chosen (``f`` holds its F).
    """
    for k in range(6):
        start[k] = pose[k] + last_step[k]
    start_worst, start_total = residual(legs, start, measured, spare)
    if start_total < total:
        pose[:] = start
        f[:] = spare
        return start_worst, start_total
    return worst, total


@njit(f'int64({_A2}, {_A2}, {_A1}, {_A2})', cache=True, nogil=True, inline='always')
def _accept(legs, vectors, settings, cols):
    """
    Test a converged warm pose: the workspace bounds, then the branch guard; carry it on.

    On success ``MODEL`` becomes f(P) and ``LAST_STEP`` P - P_pre (P_pre and F at P_pre are
    scratch rows 4 and 3).

    :return: CONVERGED, OUTSIDE_WORKSPACE or BRANCH_JUMP.
    """
    n = legs.shape[0]
    pose = vectors[POSE, :6]
    previous = vectors[SCRATCH + 4, :6]
    if not in_bounds(pose, vectors[LOW, :6], vectors[HIGH, :6]):
        return OUTSIDE_WORKSPACE
    guard_ratio = settings[GUARD_RATIO]
    if guard_ratio > 0.0 and branch_jump(pose, previous, cols, vectors[SCRATCH + 3, :n],
                                         guard_ratio):
        return BRANCH_JUMP
    model = vectors[MODEL, :n]
    measured = vectors[MEASURED, :n]
    f = vectors[F, :n]
    for i in range(n):
        model[i] = measured[i] + f[i]
    last_step = vectors[LAST_STEP, :6]
    for k in range(6):
        last_step[k] = pose[k] - previous[k]
    vectors[STATE, HAVE_STEP] = 1.0
    return CONVERGED


@njit(f'{_RESULT}({_A2}, {_A2}, {_A1}, {_A1}, int64[::1], {_A2}, {_A2}, {_A2})', cache=True,
      nogil=True)
def warm_cycle(legs, vectors, settings, values, order, cols, jac, work):
    """
    One warm cycle of the deviation-driven solver from P_pre, eqs. (21)-(22).

    The inputs in the caller's order (``values[order[i]]`` is leg i's, less ``OFFSET``) become
    L_M, and the deviation of the carried model f(P_pre) from it (and the input checks) comes
    in the same pass; with ``PREDICTOR``, the start moves to P_pre + ``LAST_STEP`` (the
    previous cycle's pose change) when F is smaller there (one residual evaluation); then
    :func:`iterate` from the start (eq. 22 decides on its deviation), the workspace test and
    the branch guard. State lives in the rows of ``vectors`` and the entries of ``settings``
    named above: a dozen arrays in two, as each argument costs time in the call from Python.

    :return: the result tuple (see ``_RESULT``); code :data:`NOT_WARM` (nothing read or
        changed) without ``HAVE_POSE``, :data:`BAD_INPUT` for a NaN, an infinite value, a leg
        length L0 + L <= 0 or values of the wrong count and :data:`INPUT_JUMP` (nothing solved
        for either; L_M is then incomplete), :data:`OUTSIDE_WORKSPACE` for a converged pose
        outside [low, high], :data:`BRANCH_JUMP` when the guard rejects it.
    """
    n = legs.shape[0]
    f = vectors[F, :n]
    pose = vectors[POSE, :6]
    state = vectors[STATE]
    scratch = vectors[SCRATCH:VECTOR_ROWS]
    condition = state[CONDITION]
    if state[HAVE_POSE] == 0.0:
        return (NOT_WARM, _INF, _INF, condition, 0, 0, 0)
    if values.shape[0] != n:
        return (BAD_INPUT, _INF, _INF, condition, 0, 0, 0)
    ok, worst, total = _deviation(legs, values, order, vectors[OFFSET, :n], vectors[MODEL, :n],
                                  vectors[MEASURED, :n], f)
    if not ok:
        return (BAD_INPUT, _INF, _INF, condition, 0, 0, 0)
    jump_m = settings[JUMP_M]
    if jump_m > 0.0 and worst > jump_m:
        return (INPUT_JUMP, worst, total, condition, 0, 0, 0)
    scratch[3, :n] = f  # F at P_pre and P_pre, for the branch guard
    scratch[4, :6] = pose
    if settings[PREDICTOR] != 0.0 and state[HAVE_STEP] != 0.0:
        worst, total = _predict(legs, pose, vectors[LAST_STEP, :6], vectors[MEASURED, :n], f,
                                worst, total, scratch[0, :6], scratch[2, :n])
    (code, worst, total, condition, gnrmd_iterations, simplified_iterations,
     factorizations) = iterate(
        legs, pose, vectors[MEASURED, :n], f, worst, total, cols, state, settings[THRESHOLD],
        settings[TOLERANCE], int(settings[BUDGET]), int(settings[RULE]),
        settings[RENEW_RATIO], settings[C_AT_HANDOVER] != 0.0, jac, work, scratch)
    if code == CONVERGED:
        code = _accept(legs, vectors, settings, cols)
    return (code, worst, total, condition, gnrmd_iterations, simplified_iterations, factorizations)


def entry_point(dispatcher):
    """
    Return the machine code's own entry of a function compiled for one signature.

    A call through it skips numba's type dispatch (~0.6 us with twenty arguments, a fifth of
    a warm cycle) but checks no type: an array of another dtype or layout is read as if it
    were the declared one. Only for callers whose arguments are the declared types by
    construction (their own preallocated arrays, bytes they checked).
    """
    (signature,) = dispatcher.signatures
    return dispatcher.overloads[signature].entry_point


class KernelResult(NamedTuple):
    """
    What :func:`iterate` and :func:`warm_cycle` return, by name (``KernelResult._make(out)``).

    :ivar code: CONVERGED ... NOT_WARM above.
    :ivar worst: max |F_i| at the pose, m.
    :ivar total: ||F||^2 at the pose, m^2.
    :ivar condition: cond(J) where C was last factorized (nan before any).
    :ivar gnrmd_iterations: full-Jacobian steps (NR, GNRMD or two-step).
    :ivar simplified_iterations: simplified Newton steps, rejected ones included.
    :ivar factorizations: Jacobian pseudoinverses computed.
    """

    code: int
    worst: float
    total: float
    condition: float
    gnrmd_iterations: int
    simplified_iterations: int
    factorizations: int


class KernelArrays(NamedTuple):
    """
    The arguments of :func:`warm_cycle` after the geometry, in its order; one per solver.

    :ivar legs: (n, 7), see the module.
    :ivar vectors: (VECTOR_ROWS, max(6, n)) state rows.
    :ivar settings: (SETTINGS,) options.
    :ivar values: (n,) the input buffer (the caller's order).
    :ivar order: (n,) int64, leg i's input is ``values[order[i]]``.
    :ivar cols: (n, 6) C by columns.
    :ivar jac: (n, 6) Jacobian scratch.
    :ivar work: (6, 6 + n) Gauss-Jordan scratch.
    """

    legs: np.ndarray
    vectors: np.ndarray
    settings: np.ndarray
    values: np.ndarray
    order: np.ndarray
    cols: np.ndarray
    jac: np.ndarray
    work: np.ndarray


def leg_table(platform_points, base_points, home_lengths) -> np.ndarray:
    """Return the ``legs`` array (n, 7) of this module from the geometry's arrays."""
    return np.ascontiguousarray(np.column_stack(
        [np.asarray(platform_points, dtype=float), np.asarray(base_points, dtype=float),
         np.asarray(home_lengths, dtype=float)]))
