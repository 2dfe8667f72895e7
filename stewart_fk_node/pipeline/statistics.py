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


"""The counts of one diagnostics period: what the node's /diagnostics and the replay report."""

from __future__ import annotations

import math
from typing import Dict, NamedTuple, Optional, Sequence

from .outcome import Cycle, FAILURE_STATUSES, REJECT_REASONS
from ..core import Status
from ..core.results import Jump, StartSource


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


def _mean(values: Sequence[int]) -> float:
    return sum(values) / len(values) if values else 0.0


class Statistics:
    """Counters of one diagnostics period (reset by :meth:`snapshot`)."""

    def __init__(self) -> None:
        self.total_solves = 0
        self.total_failures = 0
        self.total_rejected = 0
        self.total_lost = 0  # inputs_lost since the start
        self.last_stamp_ns: Optional[int] = None  # the last input's outputs', ns
        self._reset()

    def _reset(self) -> None:
        self.inputs = 0
        self.solves = 0
        self.failures = dict.fromkeys(FAILURE_STATUSES, 0)
        self.rejected = dict.fromkeys(REJECT_REASONS, 0)
        self.gnrmd_iterations = []
        self.simplified_iterations = []
        self.factorizations = 0  # the period's, in all (the sweep's mean)
        self.times_s = []
        self.cold_starts = {StartSource.NETWORK: 0, StartSource.CENTRE: 0}
        self.jumps = {Jump.INPUT: 0, Jump.BRANCH: 0}  # warm cycles solved cold instead
        self.max_residual_m = 0.0
        self.last_message = ''
        self.stamps_backwards = 0
        self.stamps_repeated = 0
        self.bad_velocities = 0
        self.condition_max = 0.0
        self.inputs_lost = 0

    def note_stamp(self, stamp_ns: Optional[int], by_node: bool = False) -> None:
        """
        Count a stamp older than or equal to the previous one; remember it.

        The message is solved as usual (its pose is right for its measurement, and the
        output keeps the input's stamp). A receipt time (``by_node``) that equals the
        previous stamp is the clock's resolution, not a driver repeating itself: not counted
        as repeated.
        """
        if stamp_ns is not None:
            last = self.last_stamp_ns
            if last is not None and stamp_ns <= last:
                if stamp_ns == last:
                    self.stamps_repeated += not by_node
                else:
                    self.stamps_backwards += 1
            self.last_stamp_ns = stamp_ns

    def record_lost(self, count: int) -> None:
        """Count inputs that never reached the node (DDS reported them lost)."""
        self.inputs_lost += count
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
        self.record_cold_start(result.guess if result.cold_start else '', result.jump)
        if result.status is Status.CONVERGED:
            self.record_solved(result.gnrmd_iterations, result.simplified_iterations,
                               result.factorizations, result.residual_max_m,
                               result.condition, cycle.solve_time_s)
            return
        self.inputs += 1
        self.times_s.append(cycle.solve_time_s)
        self.gnrmd_iterations.append(result.gnrmd_iterations)
        self.simplified_iterations.append(result.simplified_iterations)
        self.factorizations += result.factorizations
        self.failures[result.status.value] += 1
        self.total_failures += 1
        self.last_message = cycle.message

    def record_cold_start(self, guess: str, jump: str) -> None:
        """
        Count a cycle's cold start by its guess and its cause, as FKResult names them.

        :param guess: 'network' or 'centre' (any other is not counted).
        :param jump: 'input' or 'branch'; '': none.
        """
        if guess in self.cold_starts:
            self.cold_starts[guess] += 1
        if jump:
            self.jumps[jump] += 1

    def record_solved(self, gnrmd_iterations: int, simplified_iterations: int,
                      factorizations: int, residual_max_m: float, condition: float,
                      solve_time_s: float) -> None:
        """Count one input solved (also called without a Cycle, by the serialized path)."""
        self.inputs += 1
        self.solves += 1
        self.total_solves += 1
        self.times_s.append(solve_time_s)
        self.gnrmd_iterations.append(gnrmd_iterations)
        self.simplified_iterations.append(simplified_iterations)
        self.factorizations += factorizations
        if residual_max_m > self.max_residual_m:
            self.max_residual_m = residual_max_m
        if condition > self.condition_max:  # NaN (no factorization) compares False
            self.condition_max = condition

    def record_solved_many(self, stamps_ns: Sequence[int], by_node: Sequence[int],
                           gnrmd_iterations: Sequence[int],
                           simplified_iterations: Sequence[int], factorizations: Sequence[int],
                           residuals_max_m: Sequence[float], conditions: Sequence[float],
                           solve_times_s: Sequence[float]) -> None:
        """
        Count inputs solved by converged warm cycles, in order (a compiled caller's many).

        As one :meth:`note_stamp` and one :meth:`record_solved` each.
        """
        for stamp_ns, node in zip(stamps_ns, by_node):
            self.note_stamp(stamp_ns, node)
        count = len(solve_times_s)
        self.inputs += count
        self.solves += count
        self.total_solves += count
        self.times_s.extend(solve_times_s)
        self.gnrmd_iterations.extend(gnrmd_iterations)
        self.simplified_iterations.extend(simplified_iterations)
        self.factorizations += sum(factorizations)
        if count:
            self.max_residual_m = max(self.max_residual_m, max(residuals_max_m))
        for condition in conditions:
            if condition > self.condition_max:  # NaN (no factorization) compares False
                self.condition_max = condition

    def snapshot(self) -> 'PeriodStats':
        """
        Return this period's figures and start a new period.

        Plain Python over the period's lists, no numpy: it runs in the executor thread between
        two messages, where numpy's per-call overheads cost more than the sums.
        """
        times_s = self.times_s
        n = len(times_s)
        times_sorted = sorted(times_s)
        out = PeriodStats(
            inputs=self.inputs, inputs_lost=self.inputs_lost, solves=self.solves,
            failures=sum(self.failures.values()), rejected=sum(self.rejected.values()),
            failures_by_status=dict(self.failures), rejected_by_reason=dict(self.rejected),
            gnrmd_iterations_mean=_mean(self.gnrmd_iterations),
            gnrmd_iterations_max=max(self.gnrmd_iterations, default=0),
            simplified_iterations_mean=_mean(self.simplified_iterations),
            simplified_iterations_max=max(self.simplified_iterations, default=0),
            condition_max=self.condition_max, bad_velocities=self.bad_velocities,
            stamps_backwards=self.stamps_backwards, stamps_repeated=self.stamps_repeated,
            network_guesses=self.cold_starts[StartSource.NETWORK],
            centre_cold_starts=self.cold_starts[StartSource.CENTRE],
            input_jumps=self.jumps[Jump.INPUT], branch_jumps=self.jumps[Jump.BRANCH],
            solve_time_mean_us=1e6 * math.fsum(times_s) / n if n else 0.0,
            solve_time_p99_us=1e6 * percentile(times_sorted, 99.0) if n else 0.0,
            solve_time_max_us=1e6 * times_sorted[-1] if n else 0.0,
            max_residual_m=self.max_residual_m, last_message=self.last_message)
        self._reset()
        return out


class PeriodStats(NamedTuple):
    """
    One diagnostics period's figures (:meth:`Statistics.snapshot`).

    Each field is the /diagnostics key of the same name (``pipeline.diagnostics``), but for
    ``failures_by_status`` and ``rejected_by_reason`` (the keys ``failures.<status>`` and
    ``rejected.<reason>``) and ``last_message`` (the status message's detail).
    """

    inputs: int
    inputs_lost: int                 # DDS reported them lost on the way (message-lost events)
    solves: int
    failures: int
    rejected: int
    failures_by_status: Dict[str, int]
    rejected_by_reason: Dict[str, int]
    gnrmd_iterations_mean: float
    gnrmd_iterations_max: int
    simplified_iterations_mean: float
    simplified_iterations_max: int
    condition_max: float             # 0 before any factorization
    bad_velocities: int
    stamps_backwards: int
    stamps_repeated: int
    network_guesses: int             # cold starts from the network's guess
    centre_cold_starts: int
    input_jumps: int                 # warm cycles solved cold instead (FKResult.jump)
    branch_jumps: int
    solve_time_mean_us: float
    solve_time_p99_us: float
    solve_time_max_us: float
    max_residual_m: float
    last_message: str
