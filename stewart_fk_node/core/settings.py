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
The settings of a solver that may change between cycles, checked once for every caller.

Each lives in the engine's ``settings`` array (what the compiled kernel reads), so a change
takes effect at the next cycle, on the node's compiled path too.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Optional, Sequence

import numpy as np

from . import kernel
from .methods import Method


def check_positive(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f'{name}: must be a finite value > 0, got {value!r}')
    return value


def check_non_negative(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value) or value < 0.0:
        raise ValueError(f'{name}: must be a finite value >= 0, got {value!r}')
    return value


def check_iterations(name: str, value: int) -> int:
    if isinstance(value, bool) or int(value) != value or value < 1:
        raise ValueError(f'{name}: must be an integer >= 1, got {value!r}')
    return int(value)


def _as_is(settings: 'SolverSettings', value: float) -> float:
    return value


def _for_rule(settings: 'SolverSettings', threshold: float) -> float:
    # Only the deviation-driven method hands over to simplified Newton.
    return threshold if settings.method is Method.DEVIATION_DRIVEN else 0.0


class _Setting:
    """
    A checked setting: kept on the solver, and what the kernel reads in ``settings[index]``.

    :param check: (name, value) -> the value, or a ValueError naming it.
    :param to_kernel: (solver, value) -> the number the kernel reads.
    """

    def __init__(self, index: int, check: Callable[[str, Any], Any], doc: str,
                 to_kernel: Callable[['SolverSettings', Any], float] = _as_is) -> None:
        self._index = index
        self._check = check
        self._to_kernel = to_kernel
        self.__doc__ = doc

    def __set_name__(self, owner: type, name: str) -> None:
        self._name = name
        self._attribute = '_' + name

    def __get__(self, settings: Optional['SolverSettings'], owner: type = None) -> Any:
        return self if settings is None else getattr(settings, self._attribute)

    def __set__(self, settings: 'SolverSettings', value: Any) -> None:
        value = self._check(self._name, value)
        setattr(settings, self._attribute, value)
        settings._engine.settings[self._index] = float(self._to_kernel(settings, value))


class SolverSettings:
    """
    The run-time settings of :class:`~.solvers.FKSolver` (the node's ``solver.*`` parameters).

    A subclass sets ``method`` and ``_engine`` (an :class:`~.engine.Engine`) before any.
    """

    threshold_m = _Setting(kernel.THRESHOLD, check_positive,
                           'epsilon_max, m: GNRMD until max |F| < this, eq. (15).', _for_rule)
    tolerance_m = _Setting(kernel.TOLERANCE, check_positive,
                           'epsilon_min, m: converged when max |F| < this, eq. (19).')
    max_iterations = _Setting(kernel.BUDGET, check_iterations,
                              'N, steps per cycle, eq. (20).')
    jump_threshold_m = _Setting(kernel.JUMP_M, check_non_negative,
                                'Input change (m) above which a cycle is a cold start; '
                                '0 = never.')
    branch_guard_ratio = _Setting(kernel.GUARD_RATIO, check_non_negative,
                                  "The branch guard's ratio |P - P_pre| / |J+ dL|; 0 = no guard.")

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

    def _threshold_for_rule(self) -> float:
        return _for_rule(self, self._threshold_m)
