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
Forward kinematics solvers of the paper's Section III and its comparisons.

NR, GNRMD, simplified Newton, a third-order method, and the deviation-driven solver that
carries its state across cycles.

All of them run one loop (:meth:`Engine.iterate`) with different step rules and thresholds,
so there is one implementation of each equation. A numerical failure is a :class:`FKResult`
with a :class:`Status`, never an exception; a caller's mistake (bad option) is a ValueError.

Stopping tests, all on F(P) = f(P) - L_M of eq. (4) in metres:

- converged: ``max |F_i| < tolerance`` (eq. 19);
- GNRMD hands over to simplified Newton when ``max |F_i| < threshold`` (eq. 15);
- a GNRMD step is accepted when ``||F||_2`` decreases (eq. 14), with lambda halved from 1 and
  ``no_descent`` below :data:`LAMBDA_MIN`;
- a simplified Newton step is accepted when ``||F||_2`` decreases (the monitor, eq. 18);
  otherwise C is renewed at the current pose and the step taken again (if C was already
  J+ of that pose, a damped GNRMD step is taken instead);
- an accepted simplified step that shrinks ``||F||_2`` by less than :data:`RENEW_RATIO`
  marks C for renewal at the new pose (our addition: the monitor alone lets C go stale);
- at most ``max_iterations`` steps (eq. 20) for the whole cycle; rejected steps count.
"""

from __future__ import annotations

import enum
import math
from typing import Callable, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from . import cold, kernel
from .geometry import Geometry, WORKSPACE_SLACK
from .kernel import (KernelArrays, KernelResult, LAMBDA_MIN,  # noqa: F401 (part of this API)
                     SINGULAR_CONDITION)

# Renew the carried C when a simplified step shrinks ||F||_2 by less than this factor: the
# paper's monitor (18) alone (factor 1) lets C go stale until steps barely contract. In the
# compiled kernel a factorization costs about ten steps, and a C this fresh saves a step in
# many cycles at 1e-8 m (eq. 23: 2.0 -> 1.66 steps for 0.03 factorizations per cycle).
RENEW_RATIO = 0.01

# Defaults of the run-time settings (the node's solver.* parameters take them from here).
THRESHOLD_M = 1e-4    # epsilon_max, eq. (15)
TOLERANCE_M = 1e-8    # epsilon_min, eq. (19): the paper's 1e-6 cm
MAX_ITERATIONS = 10   # N, eq. (20)

# Defaults of the jump tests (our addition; 0 turns either off): an input change above
# JUMP_THRESHOLD_M in one cycle (5 m/s at 500 Hz) is solved cold from the network's guess; a
# warm solution that moved more than BRANCH_GUARD_RATIO x |J+ dL| is solved again cold.
JUMP_THRESHOLD_M = 0.01
BRANCH_GUARD_RATIO = 5.0

_INF = float('inf')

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


class StepRule(str, enum.Enum):
    """How a full-Jacobian step is taken."""

    NEWTON = 'newton'      # eq. (10): P - J+ F, lambda = 1
    DAMPED = 'damped'      # GNRMD, eq. (13)-(14): P - lambda J+ F, lambda halved from 1
    TWO_STEP = 'two_step'  # third order: Y = P - J+ F(P), P' = Y - J+(P) F(Y)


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
    :ivar guess: where the first iterate came from: 'previous', 'network', 'centre', 'given'.
    :ivar condition: 2-norm condition number of the Jacobian of the C in use (nan if none).
    :ivar message: why it failed ('' on success).
    :ivar jump: why a cycle that had a previous pose was solved from a cold start: 'input'
        (the input changed by more than ``jump_threshold_m``), 'branch' (the branch guard: the
        warm solution moved further than the input change explains), '' otherwise.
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
    guess: str
    condition: float
    message: str
    jump: str = ''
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
    arguments cost a third of a microsecond more, a tenth of a warm solve.
    ``test_core_solvers`` holds it equal to the keyword form.
    """
    _, worst, _, condition, gnrmd, simplified, factorizations = result  # KernelResult's order
    return _new(FKResult, (pose, Status.CONVERGED, gnrmd + simplified, gnrmd, simplified,
                           worst, factorizations, False, 'previous', condition, '', '', ''))


def _check_positive(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f'{name}: must be a finite value > 0, got {value!r}')
    return value


def _check_non_negative(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value) or value < 0.0:
        raise ValueError(f'{name}: must be a finite value >= 0, got {value!r}')
    return value


def _check_iterations(value: int) -> int:
    if isinstance(value, bool) or int(value) != value or value < 1:
        raise ValueError(f'max_iterations: must be an integer >= 1, got {value!r}')
    return int(value)


_RULE_CODES = {StepRule.NEWTON: kernel.RULE_NEWTON, StepRule.DAMPED: kernel.RULE_DAMPED,
               StepRule.TWO_STEP: kernel.RULE_TWO_STEP}


# Kernel code -> (status, message template, jump). A jump code is not a final status: the
# cycle is solved again from a cold start; the status stands only when no budget is left.
_STATUS_CODES = {
    kernel.CONVERGED: (Status.CONVERGED, '', ''),
    kernel.MAX_ITERATIONS: (Status.MAX_ITERATIONS,
                            'no convergence in {budget} iterations (max residual {worst:.3g} m)',
                            ''),
    kernel.SINGULAR: (Status.SINGULAR, 'singular Jacobian (condition {condition:.3g})', ''),
    kernel.NO_DESCENT: (Status.NO_DESCENT,
                        'no descent (lambda below {lambda_min:.3g}, max residual {worst:.3g} m)',
                        ''),
    kernel.DIVERGED: (Status.NO_DESCENT, 'the iteration diverged (non-finite residual)', ''),
    kernel.OUTSIDE_WORKSPACE: (Status.OUTSIDE_WORKSPACE,
                               'converged outside the workspace bounds (another assembly mode)',
                               ''),
    kernel.BAD_INPUT: (Status.INVALID_INPUT, '', ''),
    kernel.INPUT_JUMP: (Status.MAX_ITERATIONS, 'input jump of {worst:.3g} m', 'input'),
    kernel.BRANCH_JUMP: (Status.MAX_ITERATIONS,
                         'the pose jumped further than the input change explains (branch '
                         'guard) and no iterations were left to solve it again', 'branch'),
}


class _Outcome(NamedTuple):
    """What :meth:`Engine.iterate` returns; pose, F and C are in the engine's arrays."""

    status: Status
    worst: float
    gnrmd_iterations: int
    simplified_iterations: int
    factorizations: int
    message: str
    jump: str     # 'input' or 'branch' for a warm cycle to solve again cold, else ''


class _Spent(NamedTuple):
    """The work of one cycle so far (steps count against ``max_iterations``)."""

    gnrmd: int = 0
    simplified: int = 0
    factorizations: int = 0

    def add(self, outcome: _Outcome) -> '_Spent':
        return _Spent(self.gnrmd + outcome.gnrmd_iterations,
                      self.simplified + outcome.simplified_iterations,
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
    one array and the settings entries of another (see :func:`kernel.warm_cycle`); the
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
        self.scratch = self.vectors[kernel.SCRATCH:kernel.VECTOR_ROWS]
        self.home = self.legs[:, 6]  # L0_i, a view of the leg table
        self.order = np.arange(n, dtype=np.int64)  # leg i's input is values[order[i]]
        self.values = np.zeros(n)  # inputs converted from a list or tuple
        self.cols = np.zeros((n, 6))
        self.jac = np.zeros((n, 6))
        self.work = np.zeros((6, 6 + n))
        self.condition = math.nan
        self.arrays = KernelArrays(self.legs, self.vectors, self.settings, self.values,
                                   self.order, self.cols, self.jac, self.work)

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

    def evaluate(self) -> Tuple[float, float]:
        """F at ``pose`` into ``f``; return max |F_i| and ||F||^2."""
        return kernel.residual(self.legs, self.pose, self.measured, self.f)

    def pseudoinverse(self) -> float:
        """C = J+(pose) into ``cols`` (eq. 10); return cond(J) (above the limit: singular)."""
        return kernel.pseudoinverse(self.legs, self.pose, self.jac, self.cols, self.work)

    def step(self, out: np.ndarray) -> None:
        """``out`` = pose - C F (eq. 16), with the engine's C and F."""
        kernel.step(self.pose, self.cols, self.f, 1.0, out)

    def in_workspace(self) -> bool:
        """Whether ``pose`` lies within the geometry's workspace bounds."""
        return kernel.in_bounds(self.pose, self.low, self.high)

    def iterate(self, worst: float, total: float, threshold: float, tolerance: float,
                budget: int, rule: StepRule, renew_ratio: float = 1.0,
                c_at_handover: bool = True) -> _Outcome:
        """
        Iterate from ``pose`` (where F = ``f``) until converged or a failure.

        Full-Jacobian steps by ``rule`` while max |F| >= ``threshold``, simplified Newton with
        the fixed C below it. A simplified step that shrinks ||F|| by less than the factor
        ``renew_ratio`` (1 = only the paper's monitor) marks C for renewal. ``c_at_handover``
        computes C = J+(P_eps) when GNRMD hands over (eq. 17); otherwise simplified Newton
        keeps the J+ of the last GNRMD step.
        """
        result = KernelResult._make(kernel.iterate(
            self.legs, self.pose, self.measured, self.f, worst, total, self.cols, self._state,
            threshold, tolerance, budget, _RULE_CODES[rule], renew_ratio, c_at_handover,
            self.jac, self.work, self.scratch))
        return self.outcome(budget, result)

    def outcome(self, budget: int, result: KernelResult) -> _Outcome:
        """Turn a kernel result into a status and a message."""
        status, message, jump = _STATUS_CODES[result.code]
        if message:
            message = message.format(budget=budget, worst=result.worst,
                                     condition=result.condition, lambda_min=kernel.LAMBDA_MIN)
        return _Outcome(status, result.worst, result.gnrmd_iterations,
                        result.simplified_iterations, result.factorizations, message, jump)


class Method(str, enum.Enum):
    """Solver methods; all share :meth:`Engine.iterate`."""

    DEVIATION_DRIVEN = 'deviation_driven'  # Section III: GNRMD, then simplified Newton
    NEWTON = 'newton'                      # eq. (10) from the start pose
    GNRMD = 'gnrmd'                        # eq. (11)-(15) to the tolerance
    THIRD_ORDER = 'third_order'            # two-step Newton, one Jacobian per iteration


_RULES = {
    Method.DEVIATION_DRIVEN: StepRule.DAMPED,
    Method.NEWTON: StepRule.NEWTON,
    Method.GNRMD: StepRule.DAMPED,
    Method.THIRD_ORDER: StepRule.TWO_STEP,
}

InitialGuess = Callable[[Tuple[float, ...]], Optional[Sequence[float]]]


class FKSolver:
    """
    Forward kinematics for a stream of measurements, one :meth:`solve` per cycle.

    The deviation-driven method carries P_pre and C from cycle to cycle (eqs. 21-22): when
    max |f(P_pre) - L_M| < threshold it goes straight to simplified Newton with the carried C,
    else GNRMD from P_pre. With ``predictor`` (our addition) a cycle starts from
    P_pre + (P_pre - P_pre2), the pose extrapolated from the last two cycles, when F is smaller
    there than at P_pre (one residual evaluation), and eq. (22) tests the deviation of that
    start; every result is still checked against the tolerance, so the predictor changes the
    work, never the answer's accuracy.

    A cold start (first cycle, after :meth:`reset` or any failure) starts from
    ``initial_guess(L_M)`` when one is set and returns a pose, else from the workspace centre;
    a failed warm attempt falls back to a cold start in the same cycle, and a failed network
    guess to the centre, within the same ``max_iterations`` budget. A converged pose outside
    the workspace bounds is another assembly mode: status ``outside_workspace``.

    :param geometry: the platform.
    :param method: :class:`Method`.
    :param threshold_m: epsilon_max of eq. (15), m; only the deviation-driven method uses it.
    :param tolerance_m: epsilon_min of eq. (19), m.
    :param max_iterations: N of eq. (20), steps per cycle.
    :param warm_start: start each cycle from the previous solution (False: every cycle is a
        cold start, as the paper's GNRMD comparisons from a fixed pose).
    :param predictor: see above (deviation-driven only).
    :param start_pose: the cold-start pose instead of the workspace centre.
    :param initial_guess: callable L_M -> pose or None (the network, Section III.A).
    :param renew_ratio: renew C when a simplified step shrinks ||F|| by less than this factor
        (1: the paper's monitor alone).
    :param c_at_handover: in warm cycles, compute C = J+(P_eps) when GNRMD hands over (eq. 17,
        the paper); by default a warm cycle keeps the J+ of its GNRMD step from P_pre, one
        factorization less (P_eps is one small step away; the monitor still guards). Cold
        starts always follow eq. (17): their last GNRMD step can be long.
    :param jump_threshold_m: an input change max |f(P_pre) - L_M| above this (m) is a jump:
        P_pre says nothing about the new pose, so the cycle is a cold start (0: never).
    :param branch_guard_ratio: a warm solution P with |P - P_pre| > ratio |J+ dL| + 1e-5
        (2-norms; J+ dL the change the input explains) is another assembly mode: the cycle is
        solved again from a cold start (0: no guard).
    :param input_lengths: :meth:`solve` takes absolute leg lengths (m), not displacements.
    :raises ValueError: naming the argument.
    """

    def __init__(self, geometry: Geometry, method: Method = Method.DEVIATION_DRIVEN,
                 threshold_m: float = THRESHOLD_M, tolerance_m: float = TOLERANCE_M,
                 max_iterations: int = MAX_ITERATIONS, warm_start: bool = True,
                 predictor: bool = True,
                 start_pose: Optional[Sequence[float]] = None,
                 initial_guess: Optional[InitialGuess] = None,
                 renew_ratio: float = RENEW_RATIO, c_at_handover: bool = False,
                 jump_threshold_m: float = JUMP_THRESHOLD_M,
                 branch_guard_ratio: float = BRANCH_GUARD_RATIO,
                 input_lengths: bool = False) -> None:
        try:
            self.method = Method(method)
        except ValueError as exc:
            raise ValueError(f'method: one of {[m.value for m in Method]}, '
                             f'got {method!r}') from exc
        self.geometry = geometry
        self._engine = Engine(geometry)
        self._rule = _RULES[self.method]
        self._rule_code = _RULE_CODES[self._rule]
        self.threshold_m = threshold_m
        self.tolerance_m = tolerance_m
        self.max_iterations = max_iterations
        self.warm_start = bool(warm_start)
        self._set(kernel.RULE, self._rule_code)
        self._set(kernel.PREDICTOR, bool(predictor) and self.method is Method.DEVIATION_DRIVEN)
        if start_pose is None:
            start_pose = geometry.workspace_centre
        start = np.asarray(start_pose, dtype=float)
        if start.shape != (6,) or not np.all(np.isfinite(start)):
            raise ValueError(f'start_pose: expected 6 finite values, got {start_pose!r}')
        self._start = tuple(start.tolist())
        self._start_array = np.ascontiguousarray(start)
        self.initial_guess = initial_guess
        self.renew_ratio = _check_positive('renew_ratio', renew_ratio)
        self.c_at_handover = bool(c_at_handover)
        self._set(kernel.RENEW_RATIO, self.renew_ratio)
        self._set(kernel.C_AT_HANDOVER, self.c_at_handover)
        self.input_lengths = bool(input_lengths)
        if self.input_lengths:
            self._engine.offset[:] = self._engine.home
        self.jump_threshold_m = jump_threshold_m
        self.branch_guard_ratio = branch_guard_ratio
        self.reset()

    @property
    def initial_guess(self) -> Optional[InitialGuess]:
        """
        Return the cold start's first guess: callable L_M -> pose or None (None: the centre).

        One with the weights of a compiled network (``packed``, see :func:`cold.pack`), or
        none, makes a cold start one compiled call (:func:`cold.cold_cycle`); any other is
        called from Python.
        """
        return self._initial_guess

    @initial_guess.setter
    def initial_guess(self, guess: Optional[InitialGuess]) -> None:
        self._initial_guess = guess
        packed = getattr(guess, 'packed', None)
        self._network = cold.NO_NETWORK if guess is None else packed

    # Settable at run time (the node's parameters); validated here so every caller is.
    @property
    def threshold_m(self) -> float:
        """epsilon_max, m: GNRMD until max |F| < this, eq. (15)."""
        return self._threshold

    @threshold_m.setter
    def threshold_m(self, value: float) -> None:
        self._threshold = _check_positive('threshold_m', value)
        self._set(kernel.THRESHOLD, self._threshold_for_rule())

    @property
    def tolerance_m(self) -> float:
        """epsilon_min, m: converged when max |F| < this, eq. (19)."""
        return self._tolerance

    @tolerance_m.setter
    def tolerance_m(self, value: float) -> None:
        self._tolerance = _check_positive('tolerance_m', value)
        self._set(kernel.TOLERANCE, value)

    @property
    def max_iterations(self) -> int:
        """N, steps per cycle, eq. (20)."""
        return self._max_iterations

    @max_iterations.setter
    def max_iterations(self, value: int) -> None:
        self._max_iterations = _check_iterations(value)
        self._set(kernel.BUDGET, self._max_iterations)

    @property
    def jump_threshold_m(self) -> float:
        """Input change (m) above which a cycle is a cold start; 0 = never."""
        return self._jump_m

    @jump_threshold_m.setter
    def jump_threshold_m(self, value: float) -> None:
        self._jump_m = _check_non_negative('jump_threshold_m', value)
        self._set(kernel.JUMP_M, value)

    @property
    def branch_guard_ratio(self) -> float:
        """Return the branch guard's ratio |P - P_pre| / |J+ dL|; 0 = no guard."""
        return self._guard_ratio

    @branch_guard_ratio.setter
    def branch_guard_ratio(self, value: float) -> None:
        self._guard_ratio = _check_non_negative('branch_guard_ratio', value)
        self._set(kernel.GUARD_RATIO, value)

    @property
    def predictor(self) -> bool:
        """Whether warm cycles may start from the extrapolated pose (see the class)."""
        return self._engine.settings[kernel.PREDICTOR] != 0.0

    @property
    def input_order(self) -> np.ndarray:
        """Leg i's value in :meth:`solve` is ``values[input_order[i]]`` (a copy)."""
        return self._engine.order.copy()

    @input_order.setter
    def input_order(self, order: Sequence[int]) -> None:
        n = self._engine.n_legs
        array = np.asarray(order)
        if array.shape != (n,) or sorted(array.tolist()) != list(range(n)):
            raise ValueError(f'input_order: expected a permutation of 0..{n - 1}, '
                             f'got {order!r}')
        self._engine.order[:] = array

    def _set(self, index: int, value: float) -> None:
        self._engine.settings[index] = float(value)

    @property
    def previous_pose(self) -> Optional[Tuple[float, ...]]:
        """P_pre, or None before the first success / after a failure."""
        engine = self._engine
        return tuple(engine.pose.tolist()) if engine.have_pose else None

    @property
    def columns(self) -> Optional[np.ndarray]:
        """Return a copy of the carried C as an (n, 6) array of its columns; None without one."""
        engine = self._engine
        if not engine.have_pose or not engine.have_cols:
            return None
        return engine.cols.copy()

    @property
    def kernel_arrays(self) -> KernelArrays:
        """
        Return the solver's state as :func:`kernel.warm_cycle` takes it (compiled callers).

        The interface of a caller that runs the warm cycle inside its own compiled code (the
        node's serialized path): it writes the inputs into ``values`` (the caller's order, as
        :meth:`solve` takes them), calls :func:`kernel.warm_cycle` with these arrays (the
        geometry's rows, the carried state, the settings in force) and hands every result
        but a converged one to :meth:`resume`. The arrays are the same objects for the
        solver's whole life, and settings change them in place.
        """
        return self._engine.arrays

    def reset(self) -> None:
        """Forget P_pre and C: the next solve is a cold start."""
        engine = self._engine
        engine.have_pose = False
        engine.model[:] = 0.0  # f(P_pre): the displacements at P_pre
        engine.have_cols = False
        engine.condition = math.nan
        engine.have_step = False

    def _threshold_for_rule(self) -> float:
        # Only the deviation-driven method hands over to simplified Newton.
        return self._threshold if self.method is Method.DEVIATION_DRIVEN else 0.0

    def _invalid(self, error: str, message: str) -> FKResult:
        self.reset()
        return FKResult(pose=self._start, status=Status.INVALID_INPUT, iterations=0,
                        gnrmd_iterations=0, simplified_iterations=0, residual_max_m=_INF,
                        factorizations=0, cold_start=True, guess='', condition=math.nan,
                        message=message, input_error=error)

    def solve(self, values: Sequence[float]) -> FKResult:
        """
        Solve one cycle from the measured actuator values.

        :param values: n values, m: displacements L_iM (eq. 3), or absolute leg lengths with
            ``input_lengths``; leg i's is ``values[input_order[i]]`` (by default the
            geometry's leg order). A float64 array is used as it is; a list or tuple is
            copied first.
        :return: the result; on any failure P_pre and C are dropped (next cycle is cold).
        """
        engine = self._engine
        # The per-cycle path: one kernel call, eqs. (21)-(22) and the loop (or NOT_WARM).
        try:
            if values.__class__ is not np.ndarray:
                raise TypeError  # a list or tuple: numba's refusal of one costs ~150 us
            out = kernel.warm_cycle(engine.legs, engine.vectors, engine.settings, values,
                                    engine.order, engine.cols, engine.jac, engine.work)
        except TypeError:  # not an array, or one of another dtype or layout, read-only
            error, message = engine.take(values)
            if error:
                return self._invalid(error, message)
            values = engine.values
            out = kernel.warm_cycle(*engine.arrays)
        if out[0] == kernel.CONVERGED:  # the steady state
            return warm_result(tuple(engine.pose.tolist()), out)
        return self._after_warm(KernelResult._make(out), values)

    def resume(self, result: KernelResult) -> FKResult:
        """
        Turn a :func:`kernel.warm_cycle` result on :attr:`kernel_arrays` into the cycle's.

        After a failed warm cycle, or without P_pre, the cycle goes on from a cold start
        within the same budget, exactly as in :meth:`solve`.
        """
        return self._after_warm(result, self._engine.values)

    def _after_warm(self, result: KernelResult, values: Sequence[float]) -> FKResult:
        code = result.code
        if code == kernel.CONVERGED:
            return warm_result(tuple(self._engine.pose.tolist()), result)
        if self._network is not None and code != kernel.BAD_INPUT:
            solved = self._cold_compiled(result, values)
            if solved is not None:
                return solved
        if code == kernel.NOT_WARM or code == kernel.BAD_INPUT:
            error, message = self._engine.set_measured(values)
            if not error:
                error, message = self._check()
            if not error and code == kernel.BAD_INPUT:
                error, message = UNREACHABLE, 'displacements: a value too large to solve'
            if error:
                return self._invalid(error, message)
            return self._cold(None, _Spent())
        out = self._engine.outcome(self._max_iterations, result)
        return self._cold(out, _Spent(out.gnrmd_iterations, out.simplified_iterations,
                                      out.factorizations))

    def _check(self) -> Tuple[str, str]:
        """Return what is wrong with the engine's displacements: ('', '') or (error, message)."""
        measured = self._engine.measured
        if not np.all(np.isfinite(measured)):
            return NON_FINITE, 'displacements: NaN or infinite value'
        if np.min(measured + self._engine.home) <= 0.0:
            return UNREACHABLE, 'displacements: a leg length L0 + L <= 0 m'
        return '', ''

    def _keep(self) -> Tuple[float, ...]:
        """Carry a cold solution into the next cycle (warm start); return the pose."""
        engine = self._engine
        if self.warm_start:
            engine.have_pose = True
            np.add(engine.measured, engine.f, out=engine.model)
        return tuple(engine.pose.tolist())

    def _guesses(self) -> List[Tuple[str, Sequence[float]]]:
        """Return the cold starts to try in order: the network's guess (if any), the centre."""
        guesses = []
        if self.initial_guess is not None:
            guess = self.initial_guess(tuple(self._engine.measured.tolist()))
            if guess is not None:
                guesses.append(('network', guess))
        guesses.append(('centre', self._start))
        return guesses

    def _cold(self, failure: Optional[_Outcome], spent: _Spent) -> FKResult:
        """Solve from a cold start within what is left of the budget after ``spent``."""
        engine = self._engine
        jump = failure.jump if failure is not None else ''
        self.reset()
        last = failure
        source = 'previous'
        for source, guess in self._guesses():
            budget = self._max_iterations - spent.gnrmd - spent.simplified
            if budget <= 0:
                break
            engine.pose[:] = guess
            engine.have_cols = False
            worst, total = engine.evaluate()
            last = engine.iterate(worst, total, self._threshold_for_rule(), self._tolerance,
                                  budget, self._rule, self.renew_ratio, True)
            spent = spent.add(last)
            if last.status is Status.CONVERGED:
                if engine.in_workspace():
                    pose = self._keep()
                    return self._cold_result(pose, last, spent, source, jump)
                last = last._replace(
                    status=Status.OUTSIDE_WORKSPACE,
                    message=_STATUS_CODES[kernel.OUTSIDE_WORKSPACE][1])
        return self._cold_result(tuple(engine.pose.tolist()), last, spent, source, jump)

    def _cold_compiled(self, warm: KernelResult, values: Sequence[float]
                       ) -> Optional[FKResult]:
        """
        Solve the cold start after ``warm`` in one compiled call (network compiled, or none).

        :return: the result, or None for inputs that cannot be solved (nothing was solved:
            the caller says why).
        """
        engine = self._engine
        if values.__class__ is not np.ndarray or values.dtype != np.float64 \
                or not values.flags.c_contiguous:
            if engine.take(values)[0]:
                return None
            values = engine.values
        code, worst, total, condition, gnrmd, simplified, factorizations, source, budget = \
            cold.after_warm(engine.legs, engine.vectors, engine.settings, values, engine.order,
                            self._network, self._start_array, engine.cols, engine.jac,
                            engine.work, self._threshold_for_rule(), self._tolerance,
                            self._max_iterations, warm.code, warm.gnrmd_iterations,
                            warm.simplified_iterations, warm.factorizations, self.warm_start)
        if code == kernel.BAD_INPUT:
            return None
        failure = None if warm.code == kernel.NOT_WARM else \
            engine.outcome(self._max_iterations, warm)
        jump = failure.jump if failure is not None else ''
        spent = _Spent(gnrmd, simplified, factorizations)
        pose = tuple(engine.pose.tolist())
        name = cold.SOURCES[source] if source >= 0 else 'previous'
        if code < 0:  # the warm cycle spent the budget before a cold start could begin
            return self._cold_result(pose, failure, spent, name, jump)
        last = engine.outcome(budget, KernelResult(code, worst, total, condition, 0, 0, 0))
        return self._cold_result(pose, last, spent, name, jump)

    def _cold_result(self, pose: Tuple[float, ...], last: _Outcome, spent: _Spent,
                     source: str, jump: str) -> FKResult:
        return FKResult(pose=pose, status=last.status,
                        iterations=spent.gnrmd + spent.simplified,
                        gnrmd_iterations=spent.gnrmd, simplified_iterations=spent.simplified,
                        residual_max_m=last.worst, factorizations=spent.factorizations,
                        cold_start=True, guess=source, condition=self._engine.condition,
                        message='' if last.status is Status.CONVERGED else last.message,
                        jump=jump)


def solve_once(geometry: Geometry, displacements: Sequence[float],
               start_pose: Optional[Sequence[float]] = None,
               method: Method = Method.DEVIATION_DRIVEN, **options) -> FKResult:
    """
    One cold solve from ``start_pose`` (default: the workspace centre).

    :param options: as :class:`FKSolver` (threshold_m, tolerance_m, max_iterations).
    """
    solver = FKSolver(geometry, method=method, warm_start=False, start_pose=start_pose,
                      **options)
    return solver.solve(displacements)
