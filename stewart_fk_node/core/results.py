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
What a solve returns: :class:`FKResult` with a :class:`Status`, and the kernel's codes mapped.

A numerical failure is a result, never an exception; ``input_error`` says what was wrong
with an input the solver refused (:data:`INPUT_ERRORS`).
"""

from __future__ import annotations

import enum
import math
from typing import NamedTuple, Sequence, Tuple

from . import kernel
from .geometry import POSE_NAMES

# What is wrong with the input of an INVALID_INPUT result (FKResult.input_error).
WRONG_COUNT = 'wrong_count'
NOT_NUMBERS = 'not_numbers'
NON_FINITE = 'non_finite'
UNREACHABLE = 'unreachable'  # no pose has these lengths: L0 + L <= 0, or too large to solve
INPUT_ERRORS = (WRONG_COUNT, NOT_NUMBERS, NON_FINITE, UNREACHABLE)


class Status(str, enum.Enum):
    """Outcome of one solve."""

    CONVERGED = 'converged'
    MAX_ITERATIONS = 'max_iterations'
    SINGULAR = 'singular'
    NO_DESCENT = 'no_descent'
    INVALID_INPUT = 'invalid_input'
    OUTSIDE_WORKSPACE = 'outside_workspace'


class StartSource(enum.StrEnum):
    """Where a cycle's last start came from (:attr:`FKResult.guess`)."""

    PREVIOUS = 'previous'  # P_pre: a warm cycle
    NETWORK = 'network'    # the initial-guess network (Section III.A)
    CENTRE = 'centre'      # the workspace centre, or the solver's start_pose
    NONE = ''              # no start: invalid input


class Jump(enum.StrEnum):
    """Why a cycle that had P_pre was solved from a cold start (:attr:`FKResult.jump`)."""

    INPUT = 'input'    # the input changed by more than jump_threshold_m
    BRANCH = 'branch'  # the branch guard: the pose moved further than the input explains
    NONE = ''


class FKResult(NamedTuple):
    """
    One forward kinematics solution.

    :ivar pose: (roll, pitch, yaw, x, y, z) in rad and m, platform {U} in base {L}; the last
        iterate when ``status`` is not converged (never publish it then).
    :ivar status: :class:`Status`.
    :ivar iterations: steps taken (full-Jacobian + simplified).
    :ivar gnrmd_iterations: full-Jacobian steps (NR, GNRMD or two-step).
    :ivar simplified_iterations: simplified Newton steps with a fixed C (eq. 16), rejected
        ones included.
    :ivar residual_max_m: max |F_i| at ``pose``, m.
    :ivar factorizations: Jacobian pseudoinverses computed in this solve.
    :ivar cold_start: whether the solve started from a guess rather than the previous pose.
    :ivar guess: where the last start came from (:class:`StartSource`).
    :ivar condition: 2-norm condition number of the Jacobian of the C in use (nan if none).
    :ivar message: why it failed ('' on success).
    :ivar jump: why a cycle that had a previous pose was solved from a cold start
        (:class:`Jump`).
    :ivar input_error: for ``invalid_input``, one of :data:`INPUT_ERRORS`; '' otherwise.
    """

    pose: Tuple[float, ...]
    status: Status
    iterations: int
    gnrmd_iterations: int
    simplified_iterations: int
    residual_max_m: float
    factorizations: int
    cold_start: bool
    guess: StartSource
    condition: float
    message: str
    jump: Jump = Jump.NONE
    input_error: str = ''

    @property
    def success(self) -> bool:
        """Whether the pose solves the input within the tolerance and the workspace."""
        return self.status is Status.CONVERGED


_new = tuple.__new__


def warm_result(pose: Tuple[float, ...], result: Tuple) -> FKResult:
    """
    Return the FKResult of a converged warm cycle: the per-cycle path's one construction.

    :param result: a :class:`KernelResult`, or the kernel's tuple in its field order (the
        per-cycle path names no tuple it does not keep).

    Built from a tuple in :class:`FKResult`'s field order, not by keyword: keyword
    arguments cost a noticeable share of a warm solve more.
    ``test/core/test_solvers.py`` holds it equal to the keyword form.
    """
    # KernelResult's order
    _, worst, _, condition, gnrmd_iterations, simplified_iterations, factorizations = result
    return _new(FKResult, (pose, Status.CONVERGED, gnrmd_iterations + simplified_iterations,
                           gnrmd_iterations, simplified_iterations, worst, factorizations,
                           False, StartSource.PREVIOUS, condition, '', Jump.NONE, ''))


def invalid_result(start_pose: Tuple[float, ...], error: str, message: str) -> FKResult:
    """Return the FKResult of inputs no pose solves (``error``: one of INPUT_ERRORS)."""
    return FKResult(pose=start_pose, status=Status.INVALID_INPUT, iterations=0,
                    gnrmd_iterations=0, simplified_iterations=0, residual_max_m=math.inf,
                    factorizations=0, cold_start=True, guess=StartSource.NONE, condition=math.nan,
                    message=message, input_error=error)


# Kernel code -> (status, message template, jump). A jump code is not a final status: the
# cycle is solved again from a cold start; the status stands only when no budget is left.
STATUS_CODES = {
    kernel.CONVERGED: (Status.CONVERGED, '', Jump.NONE),
    kernel.MAX_ITERATIONS: (Status.MAX_ITERATIONS,
                            'no convergence in {budget} iterations (max residual {worst:.3g} m)',
                            Jump.NONE),
    kernel.SINGULAR: (Status.SINGULAR, 'singular Jacobian (condition {condition:.3g})', Jump.NONE),
    kernel.NO_DESCENT: (Status.NO_DESCENT,
                        'no descent (lambda below {lambda_min:.3g}, max residual {worst:.3g} m)',
                        Jump.NONE),
    kernel.DIVERGED: (Status.NO_DESCENT, 'the iteration diverged (non-finite residual)',
                      Jump.NONE),
    kernel.OUTSIDE_WORKSPACE: (Status.OUTSIDE_WORKSPACE,
                               'converged outside the workspace bounds: another assembly mode, '
                               'or the platform is outside the configured workspace '
                               '({outside})', Jump.NONE),
    kernel.BAD_INPUT: (Status.INVALID_INPUT, '', Jump.NONE),
    kernel.INPUT_JUMP: (Status.MAX_ITERATIONS, 'input jump of {worst:.3g} m', Jump.INPUT),
    kernel.BRANCH_JUMP: (Status.MAX_ITERATIONS,
                         'the pose jumped further than the input change explains (branch '
                         'guard) and no iterations were left to solve it again', Jump.BRANCH),
}


def outside_of(pose: Sequence[float], low: Sequence[float], high: Sequence[float]) -> str:
    """
    Name the axis of ``pose`` furthest outside [``low``, ``high``] and its bound.

    For the outside-workspace message: ``'heave 0.231 m > workspace.max 0.12 m'``. The
    distance is taken relative to each axis' range, so radians and metres compare.
    """
    worst, text = 0.0, 'within the bounds'
    for k, name in enumerate(POSE_NAMES):
        unit = 'rad' if k < 3 else 'm'
        span = max(high[k] - low[k], 1e-12)
        for over, sign, bound, which in ((pose[k] - high[k], '>', high[k], 'max'),
                                         (low[k] - pose[k], '<', low[k], 'min')):
            if over / span > worst:
                worst = over / span
                text = f'{name} {pose[k]:.4g} {unit} {sign} workspace.{which} {bound:.4g} {unit}'
    return text


def jump_of(code: int) -> Jump:
    """Return FKResult.jump for a warm cycle's kernel code."""
    entry = STATUS_CODES.get(code)
    return entry[2] if entry is not None else Jump.NONE
