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
How a solver starts cold: the network's guess (Section III.A), then the workspace centre.

A cold start (first cycle, after a reset or a failure, a jump) tries each start in turn,
within what is left of the cycle's budget, until one converges inside the workspace, in one
compiled call: this module is the Python face of ``_cold_start.pyx``. Its
``cold_cycle`` is every solver's cold start (a guess given from Python, or the compiled
network's; then the centre), ``after_warm`` takes a warm cycle's result (no P_pre, or a
failure) to it, reading the inputs when the warm cycle did not, and ``solve_cycle`` is the
whole cycle. :func:`network_guess` evaluates the n-h-6 initial-guess network (eq. 6) from
its weights packed in one array (:func:`pack`). :class:`ColdStarts` is the part of a solver
that holds its guess and starts; a guess called from Python only makes its first start.
"""

from __future__ import annotations

from typing import Callable, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from . import _cold_start
from .engine import Engine, Outcome, Spent
from .kernel import KernelResult
from .results import FKResult, Jump, jump_of, StartSource, Status
from .settings import SolverSettings


InitialGuess = Callable[[Tuple[float, ...]], Optional[Sequence[float]]]


# cold_cycle's source of the last start: none tried (the budget was spent), or which.
SOURCE_NONE, SOURCE_NETWORK, SOURCE_CENTRE = -1, 0, 1
# The code of a caller's after_warm result when it ran no cold start (no kernel code).
NOT_RUN = -100
SOURCES = (StartSource.NETWORK, StartSource.CENTRE)
NO_NETWORK = np.zeros(0)


def pack(in_offset, in_scale, w1, b1, w2, b2, out_scale, out_offset) -> np.ndarray:
    """
    Return a network's weights as :func:`network_guess` takes them: one float64 array.

    y = (sigmoid((x - in_offset) in_scale w1 + b1) w2 + b2) / out_scale + out_offset, with
    w1 of shape (n, h) and w2 (h, 6). w1 is stored by hidden unit (its transpose), so each
    unit's weights are contiguous.
    """
    n, h = np.shape(w1)
    parts = [np.array([n, h], dtype=float), in_offset, in_scale, np.transpose(w1), b1,
             np.ravel(w2), b2, out_scale, out_offset]
    return np.ascontiguousarray(np.concatenate([np.ravel(p) for p in parts]), dtype=float)


# The compiled network's guess on arrays, for Python callers (the guess called from
# Python, the bench); the cold start itself is _cold_start.cold_cycle / after_warm.
network_guess = _cold_start.py_network_guess


_NO_GUESS = np.zeros(0)


class ColdArrays(NamedTuple):
    """What ``_cold_start.after_warm`` takes beside the kernel arrays (see ``cold_arrays``)."""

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
    :param start_pose: the last start (roll, pitch, yaw in rad, x, y, z in m).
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

        One with the weights of a compiled network (``packed``, see :func:`pack`), or
        none, makes a cold start one compiled call (``_cold_start.cold_cycle``); any other is
        called from Python.
        """
        return self._initial_guess

    @initial_guess.setter
    def initial_guess(self, guess: Optional[InitialGuess]) -> None:
        self._initial_guess = guess
        self._network = NO_NETWORK if guess is None else getattr(guess, 'packed', None)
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
        on the solver's ``kernel_arrays`` may call ``_cold_start.after_warm`` next with these (the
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

        :param cold_out: what ``_cold_start.after_warm`` returned (not BAD_INPUT), on the
            engine's arrays: by this object or by a compiled caller (:attr:`cold_arrays`).
        """
        engine = self._engine
        (code, worst, total, condition, gnrmd_iterations, simplified_iterations, factorizations,
         source, budget) = cold_out
        jump = jump_of(warm.code)
        spent = Spent(gnrmd_iterations, simplified_iterations, factorizations)
        pose = tuple(engine.pose.tolist())
        name = SOURCES[source] if source >= 0 else StartSource.PREVIOUS
        if code < 0:  # the warm cycle spent the budget before a cold start could begin
            last = engine.outcome(self._settings.max_iterations, warm)
        else:
            last = engine.outcome(budget, KernelResult(code, worst, total, condition, 0, 0, 0))
        return self._result(pose, last, spent, name, jump)

    def _result(self, pose: Tuple[float, ...], last: Outcome, spent: Spent,
                source: StartSource, jump: Jump) -> FKResult:
        return FKResult(pose=pose, status=last.status,
                        iterations=spent.gnrmd_iterations + spent.simplified_iterations,
                        gnrmd_iterations=spent.gnrmd_iterations,
                        simplified_iterations=spent.simplified_iterations,
                        residual_max_m=last.worst, factorizations=spent.factorizations,
                        cold_start=True, guess=source, condition=self._engine.condition,
                        message='' if last.status is Status.CONVERGED else last.message,
                        jump=jump)
