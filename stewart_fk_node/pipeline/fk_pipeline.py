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
One JointState-to-pose cycle without ROS: used by the node and the replay tool alike.

:class:`FKPipeline` puts the pieces together: the leg matching by name (:mod:`.legs`), the
solver carried across cycles, the estimates (:mod:`.pose_estimates`), the counts the diagnostics
report (:mod:`.statistics`) and the threshold tuner (:class:`core.tuning.AutoThreshold`).
The ROS shell only converts messages.
"""

from __future__ import annotations

import time
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from .legs import LegMatcher
from .outcome import Cycle
from .pose_estimates import PoseEstimates, Twist
from .statistics import Statistics
from .threshold import ThresholdControl
from ..core import cold_start, FKResult, FKSolver, Status
from ..core.cold_start import ColdArrays
from ..core.kernel import BAD_INPUT, CONVERGED, KernelArrays, KernelResult
from ..core.results import jump_of, NOT_NUMBERS
from ..core.settings import Forwarded
from ..guess.network import load_initial_guess
from ..params.table import BY_NAME, geometry_from_params, joint_names_of, merged, PARAMS


class FKPipeline:
    """
    Match legs by name, convert lengths, solve, and count.

    :meth:`from_params` builds one as the node does (the network from
    ``initial_guess.model_path``); the constructor takes the guess as given.

    :param values: parameter values by dotted name (missing ones take their defaults).
    :param initial_guess: the network's guess callable for cold starts, or None.
    :ivar legs: the leg matching (:class:`LegMatcher`).
    :ivar solver: the solver, carried across cycles.
    :ivar estimates: the covariance, the twist and the track (:class:`PoseEstimates`).
    :ivar stats: this diagnostics period's counts (:class:`Statistics`).
    :ivar threshold: epsilon_max, fixed or tuned (:class:`ThresholdControl`); its
        ``threshold_m`` and ``auto_threshold`` are attributes here too.
    :ivar guess_note: why :meth:`from_params` found no network for cold starts, which then
        begin at the workspace centre ('' otherwise).
    :raises ValueError: naming the parameter, for a bad configuration.
    """

    def __init__(self, values: Mapping[str, Any], initial_guess=None) -> None:
        values = merged(values)
        self.geometry = geometry_from_params(values)
        self.legs = LegMatcher(joint_names_of(values, self.geometry.n_legs),
                               values['input.ignore_unknown_joints'])
        self.length_mode = values['input.length_mode']
        self.guess_note = ''
        self.solver = FKSolver(self.geometry, initial_guess=initial_guess,
                               input_lengths=self.length_mode == 'length')
        self.estimates = PoseEstimates(self.geometry, values)
        self.stats = Statistics()
        self.threshold = ThresholdControl(self.solver)
        for spec in PARAMS:  # the run-time settings, by the table
            if spec.sets:
                self.configure(spec.name, values[spec.name])

    @classmethod
    def from_params(cls, values: Mapping[str, Any]) -> 'FKPipeline':
        """
        Build the pipeline of a node with these parameters, its network loaded.

        A model that cannot serve (missing, another geometry's) leaves cold starts at the
        workspace centre, and :attr:`guess_note` says why.

        :raises ValueError: naming the parameter, for a bad configuration.
        """
        values = merged(values)
        guess, note = load_initial_guess(values['initial_guess.model_path'],
                                         geometry_from_params(values))
        pipeline = cls(values, initial_guess=guess)
        pipeline.guess_note = note
        return pipeline

    threshold_m = Forwarded('threshold', ThresholdControl)
    auto_threshold = Forwarded('threshold', ThresholdControl)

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

    @property
    def initial_guess(self):
        """Return the cold starts' guess (the solver's), None for the workspace centre."""
        return self.solver.initial_guess

    @property
    def joint_names(self) -> list:
        """Return leg i's joint name, in the geometry's leg order."""
        return self.legs.joint_names

    @property
    def kernel_arrays(self) -> KernelArrays:
        """Return the solver's state as the compiled cycle takes it (:class:`KernelArrays`)."""
        return self.solver.kernel_arrays

    @property
    def cold_arrays(self) -> Optional[ColdArrays]:
        """Return what the compiled cycle's own cold start takes (see the solver's)."""
        return self.solver.cold_arrays

    def reject(self, reason: str, message: str) -> Cycle:
        """Count an input that cannot be solved (a REJECT_REASONS entry); the next starts cold."""
        self.solver.reset()  # the next good input starts cold
        self.estimates.drop()
        cycle = Cycle(None, reason, message, 0.0)
        self.stats.record(cycle)
        return cycle

    def process(self, names: Sequence[str], positions: Sequence[float],
                stamp_ns: Optional[int] = None, by_node: bool = False) -> Cycle:
        """
        Solve one JointState (names and positions in its own order).

        ``positions`` is fastest as a float64 array (what :class:`cdr.JointStateReader`
        returns); the solver reads it in the message's order.

        A stamp older than or equal to the previous one is counted (``stamps_backwards``,
        ``stamps_repeated``) but the message is solved as usual: its pose is right for its
        measurement, and the output keeps the input's stamp.

        :param stamp_ns: the stamp of its outputs, ns, when known.
        :param by_node: ``stamp_ns`` is the receipt time (``input.stamp``), not the driver's.
        :return: the :class:`Cycle`; publish a pose only when ``cycle.success``.
        """
        self.stats.note_stamp(stamp_ns, by_node)
        if len(positions) != len(names):
            return self.reject('wrong_count', f'{len(positions)} positions for '
                               f'{len(names)} names')
        legs = self.legs
        version = legs.order_version
        reason, message = legs.match(names)
        if reason:
            return self.reject(reason, message)
        if legs.order_version != version:  # the solver reads the message's order itself
            self.solver.input_order = (legs.order if legs.gather is None
                                       else range(len(legs.order)))
        if legs.gather is not None:  # other joints came too: the legs' values taken out
            positions = np.asarray(positions, dtype=float)[legs.gather]
        start = time.perf_counter()
        result = self.solver.solve(positions)
        return self.finish(result, time.perf_counter() - start, stamp_ns)

    def finish(self, result: FKResult, elapsed_s: float, stamp_ns: Optional[int]) -> Cycle:
        """Count a solver result (the tuner, rejects, statistics); return the Cycle."""
        self.threshold.record(result.iterations, result.factorizations)
        if result.status is Status.INVALID_INPUT:
            reason = 'malformed' if result.input_error == NOT_NUMBERS else result.input_error
            return self.reject(reason, result.message)
        cycle = Cycle(result, '', result.message, elapsed_s)
        self.stats.record(cycle)
        if result.status is not Status.CONVERGED:
            self.estimates.drop()
        else:
            self.estimates.push(result.pose, stamp_ns)
        return cycle

    def take_kernel_result(self, result: tuple, stamp_ns: int, solve_time_s: float,
                           by_node: bool = False, bad_velocities: bool = False,
                           cold_out: Optional[tuple] = None) -> Optional[Cycle]:
        """
        Count a cycle a compiled caller ran on :attr:`kernel_arrays`, counted as in process.

        :param result: the warm cycle's tuple (:class:`KernelResult` fields): converged, it
            is counted without result objects (the caller pushed the pose on the track).
        :param cold_out: the cold start's (``_cold_start.after_warm``) the caller ran on
            :attr:`cold_arrays`, else None (or code :data:`cold_start.NOT_RUN`): the solver
            resumes.
            Converged, it is counted as a converged warm cycle is, with its source and cause.
        :param bad_velocities: the message's velocities could not serve (counted).
        :return: None when the caller's outputs stand (converged), else the Cycle.
        """
        self.stats.note_stamp(stamp_ns, by_node)
        if bad_velocities:
            self.stats.bad_velocities += 1
        # KernelResult's fields
        code, worst, _, condition, gnrmd_iterations, simplified_iterations, factorizations = result
        if code != CONVERGED:
            if cold_out is None or cold_out[0] != CONVERGED:
                return self._resume(result, stamp_ns, solve_time_s, cold_out)
            # Solved cold inside the call: counted here too, without result objects (the
            # cycles where latency matters most; building them cost more than the solve).
            _, worst, _, condition, gnrmd_iterations, simplified_iterations, factorizations, \
                source, _ = cold_out  # _cold_start.after_warm's fields (ColdOut)
            self.stats.record_cold_start(cold_start.SOURCES[source], jump_of(code))
        if self.threshold.tuner is not None:  # per message: no call when not tuning
            self.threshold.record(gnrmd_iterations + simplified_iterations, factorizations)
        self.stats.record_solved(gnrmd_iterations, simplified_iterations, factorizations, worst,
                                 condition, solve_time_s)
        return None

    def _resume(self, result: tuple, stamp_ns: int, solve_time_s: float,
                cold_out: Optional[tuple]) -> Cycle:
        """Finish a compiled caller's cycle that did not converge: the solver takes it up."""
        start = time.perf_counter()
        warm = KernelResult._make(result)
        if cold_out is None or cold_out[0] in (cold_start.NOT_RUN, BAD_INPUT):
            solved = self.solver.resume(warm)
        else:
            solved = self.solver.cold_result(warm, cold_out)
        return self.finish(solved, solve_time_s + time.perf_counter() - start, stamp_ns)

    def take_converged(self, stamps_ns: Sequence[int], by_node: Sequence[int],
                       bad_velocities: int, gnrmd_iterations: Sequence[int],
                       simplified_iterations: Sequence[int], factorizations: Sequence[int],
                       residuals_max_m: Sequence[float], conditions: Sequence[float],
                       solve_times_s: Sequence[float]) -> None:
        """
        Count converged warm cycles a compiled caller ran in a row.

        Each as :meth:`take_kernel_result` counts one (columns: one entry per cycle, in order).

        :param bad_velocities: how many of them had velocities that could not serve.
        """
        if self.threshold.tuner is not None:
            self.threshold.record_many([steps + simplified for steps, simplified
                                        in zip(gnrmd_iterations, simplified_iterations)],
                                       factorizations)
        self.stats.bad_velocities += bad_velocities
        self.stats.record_solved_many(stamps_ns, by_node, gnrmd_iterations,
                                      simplified_iterations, factorizations, residuals_max_m,
                                      conditions, solve_times_s)

    def twist(self, cycle: Cycle, velocities: Sequence[float],
              pinv: Optional[np.ndarray] = None) -> Optional[Twist]:
        """
        Return the twist of a solved cycle (:class:`Twist`, base axes), or None.

        From the message's velocities (in its order) when it has one finite value per name,
        else from the poses (see :meth:`PoseEstimates.twist`); velocities that cannot serve
        are counted (``bad_velocities``).

        :param pinv: J+ at the pose when already computed.
        """
        if not cycle.success:
            return None
        rates = self.legs.leg_rates(velocities) if len(velocities) else None
        if len(velocities) and rates is None:
            self.stats.bad_velocities += 1
        return self.estimates.twist(cycle.result.pose, rates, pinv)
