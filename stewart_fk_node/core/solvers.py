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
  ``no_descent`` below :data:`kernel.LAMBDA_MIN`;
- a simplified Newton step is accepted when ``||F||_2`` decreases (the monitor, eq. 18);
  otherwise C is renewed at the current pose and the step taken again (if C was already
  J+ of that pose, a damped GNRMD step is taken instead);
- an accepted simplified step that shrinks ``||F||_2`` by less than :data:`RENEW_RATIO`
  marks C for renewal at the new pose (our addition: the monitor alone lets C go stale);
- at most ``max_iterations`` steps (eq. 20) for the whole cycle; rejected steps count.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

import numpy as np

from . import batch, kernel
from .batch import BatchResult
from .cold_start import ColdStarts, InitialGuess
from .engine import Engine, Spent
from .geometry import Geometry
from .kernel import KernelArrays, KernelResult
from .methods import (BRANCH_GUARD_RATIO, JUMP_THRESHOLD_M, MAX_ITERATIONS, Method, RENEW_RATIO,
                      THRESHOLD_M, TOLERANCE_M)
from .results import FKResult, invalid_result, warm_result
from .settings import Forwarded, SolverSettings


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

    threshold_m = Forwarded('settings', SolverSettings)
    tolerance_m = Forwarded('settings', SolverSettings)
    max_iterations = Forwarded('settings', SolverSettings)
    jump_threshold_m = Forwarded('settings', SolverSettings)
    branch_guard_ratio = Forwarded('settings', SolverSettings)
    renew_ratio = Forwarded('settings', SolverSettings)
    c_at_handover = Forwarded('settings', SolverSettings)
    predictor = Forwarded('settings', SolverSettings)
    input_order = Forwarded('settings', SolverSettings)
    initial_guess = Forwarded('cold_starts', ColdStarts)
    warm_start = Forwarded('cold_starts', ColdStarts)
    cold_arrays = Forwarded('cold_starts', ColdStarts)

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
        self._compiled = self._engine.compiled
        self._compiled.finish = self._finish
        # The compiled call itself answers solver.solve(): no Python frame in a cycle that
        # converges (the method below documents it and gives the same results).
        self.solve = self._compiled.solve
        #: The run-time settings (:class:`SolverSettings`); each is an attribute here too.
        self.settings = SolverSettings(
            self._engine, self.method, threshold_m=threshold_m, tolerance_m=tolerance_m,
            max_iterations=max_iterations, predictor=predictor, renew_ratio=renew_ratio,
            c_at_handover=c_at_handover, jump_threshold_m=jump_threshold_m,
            branch_guard_ratio=branch_guard_ratio)
        #: The cold starts (:class:`ColdStarts`): ``initial_guess`` and ``warm_start`` here.
        self.cold_starts = ColdStarts(
            self._engine, self.settings,
            geometry.workspace_centre if start_pose is None else start_pose,
            initial_guess, warm_start)
        self.input_lengths = bool(input_lengths)
        if self.input_lengths:
            self._engine.offset[:] = self._engine.home
        self.reset()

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
        Return the solver's state as ``_kernel.warm_cycle`` takes it (compiled callers).

        The interface of a caller that runs the warm cycle inside its own compiled code (the
        node's serialized path): it writes the inputs into ``values`` (the caller's order, as
        :meth:`solve` takes them), calls ``_kernel.warm_cycle`` with these arrays (the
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

    def _invalid(self, error: str, message: str) -> FKResult:
        self.reset()
        return invalid_result(self.cold_starts.start_pose, error, message)

    def solve(self, values: Sequence[float]) -> FKResult:
        """
        Solve one cycle from the measured actuator values.

        :param values: n values, m: displacements L_iM (eq. 3), or absolute leg lengths with
            ``input_lengths``; leg i's is ``values[input_order[i]]`` (by default the
            geometry's leg order). A float64 array is used as it is; a list or tuple is
            copied first.
        :return: the result; on any failure P_pre and C are dropped (next cycle is cold).
        """
        return self._compiled.solve(values)

    def _finish(self, values: Sequence[float], got: Optional[tuple]) -> FKResult:
        """
        Finish a cycle the compiled call did not solve (see :class:`_solve.CompiledSolver`).

        :param got: None for values it does not take as they are (a list, a tuple, another
            dtype), else (the warm cycle's result, the cold start's or None).
        """
        engine = self._engine
        if got is None:  # converted into the input buffer first
            error, message = engine.take(values)
            if error:
                return self._invalid(error, message)
            got = self._compiled.solve_own()
            if got.__class__ is FKResult:
                return got
        warm, cold_out = got
        warm = KernelResult._make(warm)
        if cold_out is None or cold_out[0] == kernel.BAD_INPUT:
            # Bad input (the checks below say why), or a guess that runs in Python.
            return self._after_warm(warm, engine.values)
        return self.cold_starts.result(warm, cold_out)

    def cold_result(self, warm: KernelResult, cold_out: tuple) -> FKResult:
        """Return a compiled caller's cycle that went on to a cold start (see ColdStarts)."""
        return self.cold_starts.result(warm, cold_out)

    def solve_batch(self, values: Sequence[Sequence[float]]) -> BatchResult:
        """
        Solve each row of ``values`` (m, n) as one cycle, as :meth:`solve` would in turn.

        The state carries from row to row (with ``warm_start``); with a compiled network, or
        none, all rows are one compiled call and each row's ``solve_time_s`` is the solve's
        own cost. See :mod:`.batch`.
        """
        return batch.solve_batch(self, values)

    def resume(self, result: KernelResult) -> FKResult:
        """
        Turn a ``_kernel.warm_cycle`` result on :attr:`kernel_arrays` into the cycle's.

        After a failed warm cycle, or without P_pre, the cycle goes on from a cold start
        within the same budget, exactly as in :meth:`solve`.
        """
        return self._after_warm(result, self._engine.values)

    def _after_warm(self, result: KernelResult, values: Sequence[float]) -> FKResult:
        code = result.code
        if code == kernel.CONVERGED:
            return warm_result(tuple(self._engine.pose.tolist()), result)
        if code == kernel.NOT_WARM or code == kernel.BAD_INPUT:
            error, message = self._engine.set_checked(values, code == kernel.BAD_INPUT)
            if error:
                return self._invalid(error, message)
            return self.cold_starts.solve(_NO_WARM_CYCLE, Spent())
        spent = Spent(result.gnrmd_iterations, result.simplified_iterations,
                      result.factorizations)
        return self.cold_starts.solve(result, spent)


# The warm cycle of a cycle without P_pre: nothing spent, no jump.
_NO_WARM_CYCLE = KernelResult(kernel.NOT_WARM, math.inf, math.inf, math.nan, 0, 0, 0)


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
