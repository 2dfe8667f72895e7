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
from .engine import Engine, RULE_CODES
from .methods import Method, RULES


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


def check_flag(name: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_, int)) or value not in (0, 1):
        raise ValueError(f'{name}: must be true or false, got {value!r}')
    return bool(value)


def _as_is(settings: 'SolverSettings', value: float) -> float:
    return value


def _for_rule(settings: 'SolverSettings', threshold: float) -> float:
    # Only the deviation-driven method hands over to simplified Newton.
    return threshold if settings.method is Method.DEVIATION_DRIVEN else 0.0


class _Setting:
    """
    A checked setting: kept on the settings, and what the kernel reads in ``settings[index]``.

    :param check: (name, value) -> the value, or a ValueError naming it.
    :param to_kernel: (settings, value) -> the number the kernel reads.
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
        settings.engine.settings[self._index] = float(self._to_kernel(settings, value))


class SolverSettings:
    """
    The settings of one solver (the node's ``solver.*`` parameters), checked once.

    Each is kept here and written into its engine's ``settings`` array, what the compiled
    kernel reads: a change takes effect at the next cycle. :class:`~.solvers.FKSolver` owns
    one and offers its attributes as its own.

    :param engine: the solver's :class:`~.engine.Engine`.
    :param method: the solver's :class:`Method` (the rule of its steps; only the
        deviation-driven method hands over at ``threshold_m`` and has a predictor).
    :param options: a value for each setting below (as FKSolver's arguments).
    :raises ValueError: naming the setting.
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
    renew_ratio = _Setting(kernel.RENEW_RATIO, check_positive,
                           'Renew C when a simplified step shrinks ||F|| by less than this '
                           "factor (1: the paper's monitor alone).")
    c_at_handover = _Setting(kernel.C_AT_HANDOVER, check_flag,
                             'Whether a warm cycle computes C = J+(P_eps) at the handover, '
                             'eq. (17).')

    def __init__(self, engine: Engine, method: Method, **options: Any) -> None:
        self.engine = engine
        self.method = method
        engine.settings[kernel.RULE] = RULE_CODES[RULES[method]]
        predictor = options.pop('predictor')
        engine.settings[kernel.PREDICTOR] = float(bool(predictor)
                                                  and method is Method.DEVIATION_DRIVEN)
        for name in SETTINGS:
            setattr(self, name, options.pop(name))
        if options:
            raise TypeError(f'SolverSettings: unknown settings {sorted(options)}')

    @property
    def predictor(self) -> bool:
        """Whether warm cycles may start from the extrapolated pose (see FKSolver)."""
        return self.engine.settings[kernel.PREDICTOR] != 0.0

    @property
    def input_order(self) -> np.ndarray:
        """Leg i's value in :meth:`solve` is ``values[input_order[i]]`` (a copy)."""
        return self.engine.order.copy()

    @input_order.setter
    def input_order(self, order: Sequence[int]) -> None:
        n = self.engine.n_legs
        array = np.asarray(order)
        if array.shape != (n,) or sorted(array.tolist()) != list(range(n)):
            raise ValueError(f'input_order: expected a permutation of 0..{n - 1}, '
                             f'got {order!r}')
        self.engine.order[:] = array


# The settings written through to the kernel, in the order they are first set (declared).
SETTINGS = tuple(name for name, attribute in vars(SolverSettings).items()
                 if isinstance(attribute, _Setting))


class Forwarded:
    """
    An attribute of an owner's part, offered as the owner's own (composition, not mixins).

    ``threshold_m = Forwarded('settings', SolverSettings)`` on a class makes
    ``obj.threshold_m`` read and set ``obj.settings.threshold_m``, documented as it.

    :param part: the owner's attribute that holds the part.
    :param kind: the part's class (where the documentation is read).
    """

    def __init__(self, part: str, kind: type) -> None:
        self._part = part
        self._kind = kind

    def __set_name__(self, owner: type, name: str) -> None:
        self._name = name
        self.__doc__ = getattr(self._kind, name).__doc__

    def __get__(self, obj: Any, owner: type = None) -> Any:
        return self if obj is None else getattr(getattr(obj, self._part), self._name)

    def __set__(self, obj: Any, value: Any) -> None:
        setattr(getattr(obj, self._part), self._name, value)
