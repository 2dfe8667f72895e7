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

The arithmetic is C compiled from ``_kernel.pyx`` when the package is built (nothing
compiles at run time): at six legs a warm cycle is a few hundred floating-point operations,
which plain CPython spends many times longer on and numpy's per-call overhead makes worse.
This module is its Python face: the codes, the array layouts, the result's names. Every
function works on float64 arrays the caller preallocates, so a cycle allocates nothing.

Array layouts:

- ``legs`` (n, 7): platform point A_i (x, y, z in {U}), base point B_i (x, y, z in {L}), home
  length L0_i, m;
- ``pose`` (6,): roll, pitch, yaw (rad), x, y, z (m);
- ``cols`` (n, 6): C = J+ stored by columns, ``cols[j]`` = column j (the weights of F_j);
- ``work`` (6, 6 + n): Gauss-Jordan scratch; ``jac`` (n, 6) the Jacobian rows;
- ``vectors`` (:data:`VECTOR_ROWS`, max(6, n)) and ``settings`` (:data:`SETTINGS`,): the
  state and options of :func:`warm_cycle`, one row or entry each (named below).
"""

from typing import NamedTuple

import numpy as np

from . import _kernel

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

# Compiled functions on arrays (see _kernel.pyx) for Python callers (kinematics' Residual,
# the tests). Compiled callers cimport the C functions; the solver's cycle and steps from
# Python are _solve.CompiledSolver's.
residual = _kernel.py_residual
jacobian = _kernel.py_jacobian
branch_jump = _kernel.py_branch_jump
quaternion = _kernel.py_quaternion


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
