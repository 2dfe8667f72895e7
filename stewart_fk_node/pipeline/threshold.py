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


"""The threshold a pipeline solves with: set by the parameters, or tuned online."""

from __future__ import annotations

from typing import Optional, Sequence, Tuple

from ..core import FKSolver
from ..core.tuning import AutoThreshold


class ThresholdControl:
    """
    epsilon_max of one solver, fixed or tuned online (``solver.auto_threshold``).

    :class:`~.fk_pipeline.FKPipeline` owns one and offers ``threshold_m`` and
    ``auto_threshold`` as its own; every solved cycle's work goes to :meth:`record`.

    :param solver: the solver whose ``threshold_m`` this sets.
    """

    def __init__(self, solver: FKSolver) -> None:
        self._solver = solver
        #: The tuner while :attr:`auto_threshold` (:class:`AutoThreshold`), else None.
        self.tuner: Optional[AutoThreshold] = None
        #: The solver's (GNRMD, simplified) step costs, s: timed once, when first tuned.
        self.step_costs: Optional[Tuple[float, float]] = None

    @property
    def threshold_m(self) -> float:
        """epsilon_max in force, m (the tuner's while :attr:`auto_threshold`)."""
        return self._solver.threshold_m

    @threshold_m.setter
    def threshold_m(self, value: float) -> None:
        self._solver.threshold_m = value
        if self.tuner is not None:  # a new starting point for the tuner
            self.tuner = AutoThreshold(self._solver, self.step_costs, value)

    @property
    def auto_threshold(self) -> bool:
        """Whether the threshold is being tuned online."""
        return self.tuner is not None

    @auto_threshold.setter
    def auto_threshold(self, value: bool) -> None:
        if value and self.tuner is None:
            self.tuner = AutoThreshold(self._solver, self.step_costs)
            self.step_costs = self.tuner.step_costs
        elif not value:
            self.tuner = None

    def record(self, iterations: int, factorizations: int) -> None:
        """Count a solved cycle's steps and factorizations (the tuner's input, if tuning)."""
        if self.tuner is not None:
            self.tuner.record(iterations, factorizations)

    def record_many(self, iterations: Sequence[int], factorizations: Sequence[int]) -> None:
        """:meth:`record` each of cycles in a row (one entry per cycle, in order)."""
        if self.tuner is not None:
            for steps, count in zip(iterations, factorizations):
                self.tuner.record(steps, count)
