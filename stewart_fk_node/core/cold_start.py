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
How a solver starts cold: the network's guess, then the workspace centre, in one budget.

A cold start (first cycle, after a reset or a failure, a jump) tries each start in turn
until one converges inside the workspace, in one compiled call (``_cold.pyx``); a guess
called from Python only makes its first start.
"""

from __future__ import annotations

from typing import Callable, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from . import cold
from .engine import Engine, Outcome, Spent
from .kernel import KernelResult
from .results import FKResult, jump_of, Status
from .settings import SolverSettings


InitialGuess = Callable[[Tuple[float, ...]], Optional[Sequence[float]]]


_NO_GUESS = np.zeros(0)


class ColdArrays(NamedTuple):
    """What ``_cold.after_warm`` takes beside the kernel arrays (see ``cold_arrays``)."""

    net: np.ndarray
    start: np.ndarray
    warm_start: bool


class ColdStarts:
    """
    How one solver starts cold: the network's guess, then the centre, in the budget left.

    :class:`~.solvers.FKSolver` owns one and offers ``initial_guess``, ``warm_start`` and
    ``cold_arrays`` as its own. Every cold start is the compiled one; a guess called from
    Python only makes its first start.

    :param engine: the solver's :class:`~.engine.Engine` (its compiled solver runs them).
    :param settings: the solver's :class:`~.settings.SolverSettings` (the budget in force).
    :param start_pose: the last start (6 values: x, y, z in m, roll, pitch, yaw in rad).
    :param initial_guess: callable L_M -> pose or None; None: the centre only.
    :param warm_start: whether a cold solution becomes P_pre.
    :raises ValueError: naming ``start_pose``.
    """

    def __init__(self, engine: Engine, settings: SolverSettings,
                 start_pose: Sequence[float], initial_guess: Optional[InitialGuess],
                 warm_start: bool) -> None:
        start = np.asarray(start_pose, dtype=float)
        if start.shape != (6,) or not np.all(np.isfinite(start)):
            raise ValueError(f'start_pose: expected 6 finite values, got {start_pose!r}')
        self._engine = engine
        self._compiled = engine.compiled
        self._settings = settings
        self.start_pose: Tuple[float, ...] = tuple(start.tolist())
        self._start = np.ascontiguousarray(start)
        self._warm_start = bool(warm_start)
        self._network: Optional[np.ndarray] = None
        self.initial_guess = initial_guess

    @property
    def initial_guess(self) -> Optional[InitialGuess]:
        """
        Return the cold start's first guess: callable L_M -> pose or None (None: the centre).

        One with the weights of a compiled network (``packed``, see :func:`cold.pack`), or
        none, makes a cold start one compiled call (``_cold.cold_cycle``); any other is
        called from Python.
        """
        return self._initial_guess

    @initial_guess.setter
    def initial_guess(self, guess: Optional[InitialGuess]) -> None:
        self._initial_guess = guess
        self._network = cold.NO_NETWORK if guess is None else getattr(guess, 'packed', None)
        self._compiled.set_cold(self._network, self._start, self._warm_start)

    @property
    def warm_start(self) -> bool:
        """Whether a cold solution becomes P_pre, so that the next cycle is warm."""
        return self._warm_start

    @warm_start.setter
    def warm_start(self, value: bool) -> None:
        self._warm_start = bool(value)
        self._compiled.set_cold(self._network, self._start, self._warm_start)

    @property
    def cold_arrays(self) -> Optional[ColdArrays]:
        """
        Return what a compiled caller needs to go on to a cold start itself, or None.

        With a compiled network, or none, a compiled caller that runs ``_kernel.warm_cycle``
        on the solver's ``kernel_arrays`` may call ``_cold.after_warm`` next with these (the
        thresholds and the budget are in the settings) and hand its result to
        :meth:`result`; None when the guess is called from Python (onnxruntime): then
        every result but a converged one goes to the solver's ``resume``. As of the call: a
        new ``initial_guess`` makes new arrays.
        """
        if self._network is None:
            return None
        return ColdArrays(self._network, self._start, self._warm_start)

    def _first_guess(self) -> np.ndarray:
        """Return the first guess of a cold start (6 values), or an empty array for none."""
        if self.initial_guess is not None:
            guess = self.initial_guess(tuple(self._engine.measured.tolist()))
            if guess is not None:
                return np.ascontiguousarray(guess, dtype=np.float64).ravel()
        return _NO_GUESS

    def solve(self, warm: KernelResult, spent: Spent) -> FKResult:
        """
        Solve from a cold start within what is left of the budget after ``spent``.

        The compiled cold start, from the guess of an initial guess called from Python (then
        the centre): L_M is in place. ``warm``: the warm cycle's result (its jump).
        """
        out = self._compiled.cold_start(self._first_guess(), spent.gnrmd_iterations,
                                        spent.simplified_iterations, spent.factorizations)
        return self.result(warm, out)

    def result(self, warm: KernelResult, cold_out: tuple) -> FKResult:
        """
        Return the cycle's result from a warm cycle and the cold start that followed it.

        :param cold_out: what ``_cold.after_warm`` returned (not BAD_INPUT), on the
            engine's arrays: by this object or by a compiled caller (:attr:`cold_arrays`).
        """
        engine = self._engine
        (code, worst, total, condition, gnrmd_iterations, simplified_iterations, factorizations,
         source, budget) = cold_out
        jump = jump_of(warm.code)
        spent = Spent(gnrmd_iterations, simplified_iterations, factorizations)
        pose = tuple(engine.pose.tolist())
        name = cold.SOURCES[source] if source >= 0 else 'previous'
        if code < 0:  # the warm cycle spent the budget before a cold start could begin
            last = engine.outcome(self._settings.max_iterations, warm)
        else:
            last = engine.outcome(budget, KernelResult(code, worst, total, condition, 0, 0, 0))
        return self._result(pose, last, spent, name, jump)

    def _result(self, pose: Tuple[float, ...], last: Outcome, spent: Spent,
                source: str, jump: str) -> FKResult:
        return FKResult(pose=pose, status=last.status,
                        iterations=spent.gnrmd_iterations + spent.simplified_iterations,
                        gnrmd_iterations=spent.gnrmd_iterations,
                        simplified_iterations=spent.simplified_iterations,
                        residual_max_m=last.worst, factorizations=spent.factorizations,
                        cold_start=True, guess=source, condition=self._engine.condition,
                        message='' if last.status is Status.CONVERGED else last.message,
                        jump=jump)
