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

:class:`FKPipeline` owns the geometry, the leg matching by name, the length mode, the solver
(carried across cycles) and the statistics that the diagnostics report. The ROS shell only
converts messages.
"""

from __future__ import annotations

import math
import time
from typing import Any, Dict, List, Mapping, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from .core import FKResult, FKSolver, Residual, Status
from .core.estimates import NO_STAMP, track_arrays, track_interval, track_push, TRACKED
from .core.kernel import CONVERGED, KernelArrays, KernelResult
from .core.results import NOT_NUMBERS
from .core.tuning import AutoThreshold
from .core.uncertainty import (length_variances, pose_covariance, sensitivity,
                               twist_from_poses, twist_from_rates)
from .params import BY_NAME, geometry_from_params, joint_names_of, merged, PARAMS

# Reasons a message is rejected before solving, as counted in the diagnostics.
REJECT_REASONS = ('malformed', 'wrong_count', 'missing_names', 'unknown_names',
                  'duplicate_names', 'non_finite', 'unreachable')
# Twist sources.
TWIST_FROM_VELOCITY = 'velocity'
TWIST_FROM_POSES = 'poses'

Twist = Tuple[np.ndarray, np.ndarray, str]
FAILURE_STATUSES = tuple(s.value for s in Status
                         if s not in (Status.CONVERGED, Status.INVALID_INPUT))


class Cycle(NamedTuple):
    """
    The outcome of one input message.

    :ivar result: the solver's result, or None when the message was rejected before solving.
    :ivar reject: a REJECT_REASONS entry, '' when solved.
    :ivar message: why it was rejected or failed ('' on success).
    :ivar solve_time_s: time spent in the solver (s).
    """

    result: Optional[FKResult]
    reject: str
    message: str
    solve_time_s: float

    @property
    def success(self) -> bool:
        """Whether a pose may be published."""
        return self.result is not None and self.result.status is Status.CONVERGED


def percentile(values_sorted: Sequence[float], q: float) -> float:
    """
    Return the q-th percentile of ascending ``values_sorted`` (numpy's default 'linear').

    :raises ValueError: for no values or q outside [0, 100].
    """
    if not values_sorted:
        raise ValueError('values_sorted: expected at least one value')
    if not 0.0 <= q <= 100.0:
        raise ValueError(f'q: expected a percentage in [0, 100], got {q!r}')
    position = (len(values_sorted) - 1) * q / 100.0
    below = int(math.floor(position))
    above = min(below + 1, len(values_sorted) - 1)
    fraction = position - below
    return values_sorted[below] + (values_sorted[above] - values_sorted[below]) * fraction


class Statistics:
    """Counters of one diagnostics period (reset by :meth:`snapshot`)."""

    def __init__(self) -> None:
        self.total_solves = 0
        self.total_failures = 0
        self.total_rejected = 0
        self.total_lost = 0
        self._reset()

    def _reset(self) -> None:
        self.inputs = 0
        self.solves = 0
        self.failures = dict.fromkeys(FAILURE_STATUSES, 0)
        self.rejected = dict.fromkeys(REJECT_REASONS, 0)
        self.gnrmd = []
        self.simplified = []
        self.times_s = []
        self.cold_starts = {'network': 0, 'centre': 0}
        self.jumps = {'input': 0, 'branch': 0}  # warm cycles solved cold instead (FKResult.jump)
        self.max_residual_m = 0.0
        self.last_message = ''
        self.stamps_backwards = 0
        self.stamps_repeated = 0
        self.bad_velocities = 0
        self.max_condition = 0.0
        self.lost = 0

    def record_lost(self, count: int) -> None:
        """Count inputs that never reached the node (DDS reported them lost)."""
        self.lost += count
        self.total_lost += count

    def record(self, cycle: Cycle) -> None:
        """Count one input."""
        result = cycle.result
        if cycle.reject:
            self.inputs += 1
            self.rejected[cycle.reject] += 1
            self.total_rejected += 1
            self.last_message = cycle.message
            return
        if result.cold_start and result.guess in self.cold_starts:
            self.cold_starts[result.guess] += 1
        if result.jump:
            self.jumps[result.jump] += 1
        if result.status is Status.CONVERGED:
            self.record_solved(result.gnrmd_iterations, result.simplified_iterations,
                               result.residual_max_m, result.condition, cycle.solve_time_s)
            return
        self.inputs += 1
        self.times_s.append(cycle.solve_time_s)
        self.gnrmd.append(result.gnrmd_iterations)
        self.simplified.append(result.simplified_iterations)
        self.failures[result.status.value] += 1
        self.total_failures += 1
        self.last_message = cycle.message

    def record_solved(self, gnrmd_iterations: int, simplified_iterations: int,
                      residual_max_m: float, condition: float, solve_time_s: float) -> None:
        """Count one input solved (also called without a Cycle, by the serialized path)."""
        self.inputs += 1
        self.solves += 1
        self.total_solves += 1
        self.times_s.append(solve_time_s)
        self.gnrmd.append(gnrmd_iterations)
        self.simplified.append(simplified_iterations)
        if residual_max_m > self.max_residual_m:
            self.max_residual_m = residual_max_m
        if condition > self.max_condition:  # NaN (no factorization) compares False
            self.max_condition = condition

    def snapshot(self) -> Dict[str, Any]:
        """
        Return this period's figures and start a new period.

        Plain Python over the period's lists, no numpy: it runs in the executor thread between
        two messages, and numpy's per-call overheads made it ~0.5 ms with cold caches.
        """
        gnrmd, simplified, times_s = self.gnrmd, self.simplified, self.times_s
        n = len(times_s)
        times_sorted = sorted(times_s)
        out = {
            'inputs': self.inputs,
            'solves': self.solves,
            'failures': dict(self.failures),
            'rejected': dict(self.rejected),
            'gnrmd_mean': sum(gnrmd) / len(gnrmd) if gnrmd else 0.0,
            'gnrmd_max': int(max(gnrmd)) if gnrmd else 0,
            'simplified_mean': sum(simplified) / len(simplified) if simplified else 0.0,
            'simplified_max': int(max(simplified)) if simplified else 0,
            'cold_starts': dict(self.cold_starts),
            'jumps': dict(self.jumps),
            'time_mean_us': 1e6 * math.fsum(times_s) / n if n else 0.0,
            'time_p99_us': 1e6 * percentile(times_sorted, 99.0) if n else 0.0,
            'time_max_us': 1e6 * times_sorted[-1] if n else 0.0,
            'max_residual_m': self.max_residual_m,
            'last_message': self.last_message,
            'stamps_backwards': self.stamps_backwards,
            'stamps_repeated': self.stamps_repeated,
            'bad_velocities': self.bad_velocities,
            'max_condition': self.max_condition,
            'lost': self.lost,
        }
        self._reset()
        return out


class FKPipeline:
    """
    Match legs by name, convert lengths, solve, and count.

    :param values: parameter values by dotted name (missing ones take their defaults).
    :param initial_guess: the network's guess callable for cold starts, or None.
    :raises ValueError: naming the parameter, for a bad configuration.
    """

    def __init__(self, values: Mapping[str, Any], initial_guess=None) -> None:
        values = merged(values)
        self.geometry = geometry_from_params(values)
        n = self.geometry.n_legs
        self.joint_names = names = joint_names_of(values, n)
        self._index = {name: i for i, name in enumerate(names)}
        self.length_mode = values['input.length_mode']
        self.solver = FKSolver(self.geometry, initial_guess=initial_guess,
                               input_lengths=self.length_mode == 'length')
        try:
            self._variances = length_variances(values['input.length_stddev'], n)
        except ValueError as exc:
            raise ValueError(str(exc).replace('stddev_m', 'input.length_stddev')) from None
        self._residual = Residual(self.geometry)
        self._tuner: Optional[AutoThreshold] = None
        self._step_costs: Optional[Tuple[float, float]] = None  # timed once, when first tuned
        self.stats = Statistics()
        for spec in PARAMS:  # the run-time settings, by the table
            if spec.sets:
                self.configure(spec.name, values[spec.name])
        # The last two solved poses and their stamps, for a twist from pose differences:
        # arrays that the compiled cycle (cycle.fast_path) pushes onto too.
        self.track, self.track_stamps = track_arrays()
        # The names the solver's leg order was made from (None after a mismatch), and a count
        # of the times the order was made or dropped: a caller that cached the layout of
        # those names (the serialized path) tells by it that they no longer hold.
        self.matched_names: Optional[List[str]] = None
        self.order_version = 0
        self.ignore_unknown_joints = bool(values['input.ignore_unknown_joints'])
        self._gather: Optional[np.ndarray] = None  # message indices of the legs, if needed
        self._order: Optional[List[int]] = None
        self._last_stamp_ns: Optional[int] = None

    def _match(self, names: Sequence[str]) -> Tuple[Optional[List[int]], str, str]:
        """Return the message index of each leg, or a reject reason and message."""
        index = self._index
        unknown = [name for name in names if name not in index]
        if unknown and not self.ignore_unknown_joints:
            return None, 'unknown_names', (f'unknown joint names {unknown[:6]}; joint_names '
                                           f'expects {self.joint_names} (or set '
                                           'input.ignore_unknown_joints)')
        legs = [name for name in names if name in index]
        if len(set(legs)) != len(legs):
            return None, 'duplicate_names', 'duplicate joint names'
        missing = [name for name in self.joint_names if name not in set(legs)]
        if missing:
            return None, 'missing_names', (f'missing joints {missing[:6]} (joint_names '
                                           f'expects {self.joint_names})')
        position = {name: k for k, name in enumerate(names) if name in index}
        return [position[name] for name in self.joint_names], '', ''

    def reject(self, reason: str, message: str) -> Cycle:
        """Count an input that cannot be solved (a REJECT_REASONS entry); the next starts cold."""
        self.solver.reset()  # the next good input starts cold
        self.track_stamps[TRACKED] = 0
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
        self.note_stamp(stamp_ns, by_node)
        if len(positions) != len(names):
            return self.reject('wrong_count', f'{len(positions)} positions for '
                               f'{len(names)} names')
        if names != self.matched_names:  # cache: drivers send the same names every time
            order, reason, message = self._match(list(names))
            self.order_version += 1
            if order is None:
                self.matched_names = None
                return self.reject(reason, message)
            self.matched_names = list(names)
            self._order = order
            # The solver reads the message's order itself, unless other joints come too:
            # then the legs' values are taken out first.
            self._gather = np.array(order) if len(names) != len(order) else None
            self.solver.input_order = order if self._gather is None else range(len(order))
        if self._gather is not None:
            positions = np.asarray(positions, dtype=float)[self._gather]
        start = time.perf_counter()
        result = self.solver.solve(positions)
        return self.finish(result, time.perf_counter() - start, stamp_ns)

    @property
    def last_stamp_ns(self) -> Optional[int]:
        """Return the stamp of the last input's outputs (ns), None before one."""
        return self._last_stamp_ns

    def note_stamp(self, stamp_ns: Optional[int], by_node: bool = False) -> None:
        """
        Count a stamp older than or equal to the previous one (see :meth:`process`).

        A receipt time (``by_node``) that equals the previous stamp is the clock's
        resolution, not a driver repeating itself: not counted as repeated.
        """
        if stamp_ns is not None:
            last = self._last_stamp_ns
            if last is not None and stamp_ns <= last:
                if stamp_ns == last:
                    self.stats.stamps_repeated += not by_node
                else:
                    self.stats.stamps_backwards += 1
            self._last_stamp_ns = stamp_ns

    def finish(self, result: FKResult, elapsed_s: float, stamp_ns: Optional[int]) -> Cycle:
        """Count a solver result (the tuner, rejects, statistics); return the Cycle."""
        if self._tuner is not None:
            self._tuner.record(result.iterations, result.factorizations)
        if result.status is Status.INVALID_INPUT:
            reason = 'malformed' if result.input_error == NOT_NUMBERS else result.input_error
            return self.reject(reason, result.message)
        cycle = Cycle(result, '', result.message, elapsed_s)
        self.stats.record(cycle)
        if result.status is Status.CONVERGED:
            track_push(self.track, self.track_stamps, np.asarray(result.pose, dtype=float),
                       NO_STAMP if stamp_ns is None else stamp_ns)
        else:
            self.track_stamps[TRACKED] = 0
        return cycle

    @property
    def kernel_arrays(self) -> KernelArrays:
        """Return the solver's state as the compiled cycle takes it (:class:`KernelArrays`)."""
        return self.solver.kernel_arrays

    def take_kernel_result(self, result: tuple, stamp_ns: int, solve_time_s: float,
                           by_node: bool = False, bad_velocities: bool = False
                           ) -> Optional[Cycle]:
        """
        Count a warm cycle a compiled caller ran on :attr:`kernel_arrays`; finish a failed one.

        The steady state (converged) is counted without result objects: None, and the caller
        has pushed the pose onto :attr:`track` and written its outputs. Any other result is
        taken up by :meth:`FKSolver.resume` (a cold start, a retry, a failure) and counted as
        :meth:`process` counts: its :class:`Cycle`.

        :param result: the kernel's result tuple (:class:`KernelResult` fields).
        :param bad_velocities: the message's velocities could not serve (counted).
        """
        self.note_stamp(stamp_ns, by_node)
        if bad_velocities:
            self.stats.bad_velocities += 1
        code, worst, _, condition, gnrmd, simplified, factorizations = result  # KernelResult
        if code != CONVERGED:
            start = time.perf_counter()
            solved = self.solver.resume(KernelResult._make(result))
            return self.finish(solved, solve_time_s + time.perf_counter() - start, stamp_ns)
        if self._tuner is not None:
            self._tuner.record(gnrmd + simplified, factorizations)
        self.stats.record_solved(gnrmd, simplified, worst, condition, solve_time_s)
        return None

    def sensitivity(self, pose: Sequence[float]) -> Tuple[np.ndarray, float]:
        """Return J+ at ``pose`` (6, n) and the 2-norm condition number of J (eq. 8)."""
        return sensitivity(self._residual.jacobian_rows(pose))

    @property
    def variances_m2(self) -> np.ndarray:
        """Return the leg measurements' variances (n,), m^2, from ``input.length_stddev``."""
        return self._variances

    def covariance(self, pose: Sequence[float], pinv: np.ndarray) -> np.ndarray:
        """Pose covariance, ROS order (x, y, z, rot X, rot Y, rot Z), from the leg noise."""
        return pose_covariance(pinv, pose, self._variances)

    def twist(self, cycle: Cycle, velocities: Sequence[float],
              pinv: Optional[np.ndarray] = None) -> Optional[Twist]:
        """
        Return (linear m/s, angular rad/s, source) of a solved cycle, base axes, or None.

        From the message's velocities (P_dot = J+ L_dot) when it has one finite value per
        name, else from this pose and the previous one over their stamps; None after a cold
        start or when the stamps do not increase.

        :param pinv: J+ at the pose when already computed.
        """
        if not cycle.success:
            return None
        pose = cycle.result.pose
        if len(velocities):
            rates = None
            if len(velocities) == len(self.matched_names or ()):
                rates = [velocities[k] for k in self._order]
                if not math.isfinite(sum(rates)):
                    rates = None
            if rates is not None:
                if pinv is None:
                    pinv = self.sensitivity(pose)[0]
                linear, angular = twist_from_rates(pinv, pose, rates)
                return linear, angular, TWIST_FROM_VELOCITY
            self.stats.bad_velocities += 1
        found = twist_from_poses(self.track[0], pose, track_interval(self.track_stamps))
        if found is None:
            return None
        return found[0], found[1], TWIST_FROM_POSES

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
