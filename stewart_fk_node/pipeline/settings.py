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


"""The pipeline's run-time parameters: applied by the table, the threshold tuned or not."""

from __future__ import annotations

from typing import Any

from ..core.tuning import AutoThreshold
from ..params import BY_NAME


class PipelineSettings:
    """
    The ``solver.*`` parameters of :class:`~.fk_pipeline.FKPipeline`, set by the table.

    A subclass sets ``solver``, ``_tuner`` (an :class:`AutoThreshold` while tuning, else
    None) and ``_step_costs`` (None until first tuned) before any.
    """

    @property
    def threshold_m(self) -> float:
        """epsilon_max in force, m (the tuner's while :attr:`auto_threshold`)."""
        return self.solver.threshold_m

    @threshold_m.setter
    def threshold_m(self, value: float) -> None:
        self.solver.threshold_m = value
        if self._tuner is not None:  # a new starting point for the tuner
            self._tuner = AutoThreshold(self.solver, self._step_costs, value)

    @property
    def auto_threshold(self) -> bool:
        """Whether the threshold is being tuned online."""
        return self._tuner is not None

    @auto_threshold.setter
    def auto_threshold(self, value: bool) -> None:
        if value and self._tuner is None:
            self._tuner = AutoThreshold(self.solver, self._step_costs)
            self._step_costs = self._tuner.step_costs
        elif not value:
            self._tuner = None

    def configure(self, name: str, value: Any) -> None:
        """
        Apply a run-time parameter by the table: its ``sets`` names the attribute.

        Parameters the pipeline does not own (diagnostics.*, rclpy's) are left alone.

        :raises ValueError: naming the attribute, for a value the solver refuses.
        """
        spec = BY_NAME.get(name)
        if spec is None or not spec.sets:
            return
        owner, attribute = spec.sets.split('.')
        setattr(self if owner == 'pipeline' else self.solver, attribute, value)
