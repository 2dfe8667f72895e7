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
The one iteration loop of every method, over one geometry's preallocated state.

:class:`Engine` holds the arrays the compiled kernel works on (:mod:`.kernel`) and turns a
kernel result into a status and a message (:class:`Outcome`); the step rule
(:class:`StepRule`) is what the methods differ in.
"""

from __future__ import annotations

import enum
import math
from typing import NamedTuple, Sequence, Tuple

import numpy as np

from . import kernel
from ._solve import CompiledSolver
from .geometry import Geometry, WORKSPACE_SLACK
from .kernel import KernelArrays, KernelResult
from .results import (FKResult, NON_FINITE, NOT_NUMBERS, outside_of, Status, STATUS_CODES,
                      UNREACHABLE, WRONG_COUNT)


class StepRule(str, enum.Enum):
    """How a full-Jacobian step is taken."""

    NEWTON = 'newton'      # eq. (10): P - J+ F, lambda = 1
    DAMPED = 'damped'      # GNRMD, eq. (13)-(14): P - lambda J+ F, lambda halved from 1
    TWO_STEP = 'two_step'  # third order: Y = P - J+ F(P), P' = Y - J+(P) F(Y)


RULE_CODES = {StepRule.NEWTON: kernel.RULE_NEWTON, StepRule.DAMPED: kernel.RULE_DAMPED,
              StepRule.TWO_STEP: kernel.RULE_TWO_STEP}


class Outcome(NamedTuple):
    """What :meth:`Engine.iterate` returns; pose, F and C are in the engine's arrays."""

    status: Status
    worst: float
    gnrmd_iterations: int
    simplified_iterations: int
    factorizations: int
    message: str
    jump: str     # 'input' or 'branch' for a warm cycle to solve again cold, else ''


class Spent(NamedTuple):
    """The work of one cycle so far (steps count against ``max_iterations``)."""

    gnrmd_iterations: int = 0
    simplified_iterations: int = 0
    factorizations: int = 0

    def add(self, outcome: Outcome) -> 'Spent':
        return Spent(self.gnrmd_iterations + outcome.gnrmd_iterations,
                     self.simplified_iterations + outcome.simplified_iterations,
                     self.factorizations + outcome.factorizations)


def _state_flag(column: int, doc: str) -> property:
    """Return a bool property over a column of the engine's STATE row (the kernel's flags)."""
    def get(self) -> bool:
        return self._state[column] != 0.0

    def put(self, value: bool) -> None:
        self._state[column] = 1.0 if value else 0.0
    return property(get, put, doc=doc)


class Engine:
    """
    The shared iteration loop over one geometry and its state, all in preallocated arrays.

    Each :class:`FKSolver` owns one; :func:`.tuning.calibrate` times one of its own.

    ``pose``, ``f`` (F at pose), ``cols`` (C by columns, valid when ``have_cols``) and
    ``condition`` are what :meth:`iterate` reads and updates in place. The vectors are rows of
    one array and the settings entries of another (see ``_kernel.warm_cycle``); the
    attributes here are views of them.
    """

    def __init__(self, geometry: Geometry) -> None:
        self.geometry = geometry
        self.n_legs = n = geometry.n_legs
        self.legs = kernel.leg_table(geometry.platform_points, geometry.base_points,
                                     geometry.home_lengths)
        self.vectors = np.zeros((kernel.VECTOR_ROWS, max(6, n)))
        self.settings = np.zeros(kernel.SETTINGS)
        self.model = self.vectors[kernel.MODEL, :n]
        self.measured = self.vectors[kernel.MEASURED, :n]
        self.f = self.vectors[kernel.F, :n]
        self.pose = self.vectors[kernel.POSE, :6]
        self.last_step = self.vectors[kernel.LAST_STEP, :6]
        self.low = self.vectors[kernel.LOW, :6]
        self.high = self.vectors[kernel.HIGH, :6]
        self.low[:] = geometry.workspace_min - WORKSPACE_SLACK  # as Geometry.in_workspace
        self.high[:] = geometry.workspace_max + WORKSPACE_SLACK
        self.offset = self.vectors[kernel.OFFSET, :n]
        self._state = self.vectors[kernel.STATE]
        self.home = self.legs[:, 6]  # L0_i, a view of the leg table
        self.order = np.arange(n, dtype=np.int64)  # leg i's input is values[order[i]]
        self.values = np.zeros(n)  # inputs converted from a list or tuple
        self.cols = np.zeros((n, 6))
        self.jac = np.zeros((n, 6))
        self.work = np.zeros((6, 6 + n))
        self.condition = math.nan
        self.arrays = KernelArrays(self.legs, self.vectors, self.settings, self.values,
                                   self.order, self.cols, self.jac, self.work)
        # The compiled cycle and steps on these arrays (its ``finish``: the owner's).
        self.compiled = CompiledSolver(self.arrays, FKResult, Status.CONVERGED)

    have_cols = _state_flag(kernel.HAVE_COLS, 'Whether ``cols`` holds a C.')
    have_step = _state_flag(kernel.HAVE_STEP,
                            'Whether ``last_step`` holds the pose change of the last warm cycle.')
    have_pose = _state_flag(kernel.HAVE_POSE,
                            'Whether ``pose`` holds P_pre (and ``model`` f(P_pre)): warm.')

    @property
    def condition(self) -> float:
        """cond(J) where C was last factorized (nan before any)."""
        return float(self._state[kernel.CONDITION])

    @condition.setter
    def condition(self, value: float) -> None:
        self._state[kernel.CONDITION] = value

    def take(self, values: Sequence[float]) -> Tuple[str, str]:
        """Copy inputs (the caller's order) into ``values``; ('', '') or (error, message)."""
        try:
            if len(values) != self.n_legs:
                return WRONG_COUNT, (f'displacements: expected {self.n_legs} values, got '
                                     f'{len(values)}')
            self.values[:] = values
        except (TypeError, ValueError):
            return NOT_NUMBERS, 'displacements: expected numbers'
        return '', ''

    def set_measured(self, values: Sequence[float]) -> Tuple[str, str]:
        """L_M from inputs in the caller's order (see ``order``, ``offset``); as :meth:`take`."""
        problem = self.take(values)
        if not problem[0]:
            np.subtract(self.values[self.order], self.offset, out=self.measured)
        return problem

    def set_checked(self, values: Sequence[float], too_large: bool = False) -> Tuple[str, str]:
        """
        Set L_M as :meth:`set_measured` does; refuse what no pose solves.

        :param too_large: the compiled warm cycle refused values that passed these (their
            deviations' squares overflow).
        :return: ('', '') or (error, message).
        """
        problem = self.set_measured(values)
        if problem[0]:
            return problem
        if not np.all(np.isfinite(self.measured)):
            return NON_FINITE, 'displacements: NaN or infinite value'
        if np.min(self.measured + self.home) <= 0.0:
            return UNREACHABLE, 'displacements: a leg length L0 + L <= 0 m'
        with np.errstate(over='ignore'):  # the compiled check: squares that overflow
            overflow = not math.isfinite(float(np.dot(self.measured, self.measured)))
        if too_large or overflow:
            return UNREACHABLE, 'displacements: a value too large to solve'
        return '', ''

    def evaluate(self) -> Tuple[float, float]:
        """F at ``pose`` into ``f``; return max |F_i| and ||F||^2."""
        return self.compiled.evaluate()

    def pseudoinverse(self) -> float:
        """C = J+(pose) into ``cols`` (eq. 10); return cond(J) (above the limit: singular)."""
        return self.compiled.pseudoinverse()

    def trial_step(self) -> None:
        """One simplified step's work, not taken: pose - C F (eq. 16) and F there (scratch)."""
        self.compiled.trial_step()

    def in_workspace(self) -> bool:
        """Whether ``pose`` lies within the geometry's workspace bounds."""
        return self.compiled.in_workspace()

    def outside(self) -> str:
        """Name the axis of ``pose`` furthest outside the workspace bounds, and the bound."""
        return outside_of(self.pose.tolist(), self.geometry.workspace_min.tolist(),
                          self.geometry.workspace_max.tolist())

    def iterate(self, worst: float, total: float, threshold: float, tolerance: float,
                budget: int, rule: StepRule, renew_ratio: float = 1.0,
                c_at_handover: bool = True) -> Outcome:
        """
        Iterate from ``pose`` (where F = ``f``) until converged or a failure.

        Full-Jacobian steps by ``rule`` while max |F| >= ``threshold``, simplified Newton with
        the fixed C below it. A simplified step that shrinks ||F|| by less than the factor
        ``renew_ratio`` (1 = only the paper's monitor) marks C for renewal. ``c_at_handover``
        computes C = J+(P_eps) when GNRMD hands over (eq. 17); otherwise simplified Newton
        keeps the J+ of the last GNRMD step.
        """
        result = KernelResult._make(self.compiled.iterate(
            worst, total, threshold, tolerance, budget, RULE_CODES[rule], renew_ratio,
            c_at_handover))
        return self.outcome(budget, result)

    def outcome(self, budget: int, result: KernelResult) -> Outcome:
        """Turn a kernel result into a status and a message."""
        status, message, jump = STATUS_CODES[result.code]
        if message:
            outside = '' if result.code != kernel.OUTSIDE_WORKSPACE else self.outside()
            message = message.format(budget=budget, worst=result.worst,
                                     condition=result.condition, lambda_min=kernel.LAMBDA_MIN,
                                     outside=outside)
        return Outcome(status, result.worst, result.gnrmd_iterations,
                       result.simplified_iterations, result.factorizations, message, jump)
