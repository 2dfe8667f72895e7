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
Self-tuning threshold (the paper's future work): pick epsilon_max online for speed.

The threshold trades GNRMD steps (a Jacobian factorization each) against simplified Newton
steps (cheap, slower to converge); the best value depends on the motion. The tuner walks a
grid in log space: it scores a window of cycles at the current threshold and at each
neighbour, moves to the cheapest, and keeps probing so that it follows a changing motion.

A cycle's score is its solve time estimated from its work: steps x the time of a step plus
factorizations x the time of a factorization, both timed once on this machine
(:func:`calibrate`). Wall-clock times of single cycles on a shared machine are dominated by
preemption, which made a timing-driven tuner wander.
"""

from __future__ import annotations

import math
import statistics
import time
from typing import List, Optional, Sequence, Tuple

from .engine import Engine

# The grid: 1e-6 m ... 1e-2 m in factors of two (a threshold below the tolerance would make
# every step a GNRMD step; above 1 cm GNRMD would hardly ever run).
GRID_MIN_M = 1e-6
GRID_MAX_M = 1e-2
GRID_FACTOR = 2.0
WINDOW = 200  # cycles per measurement (0.4 s at 500 Hz)
EXPLOIT = 12  # windows at a settled threshold between two probes of its neighbours
MARGIN = 0.95  # a smaller threshold must be 5 % faster to win
TIE = 1.0 + 1e-9  # a larger one wins a tie: on a plateau, larger thresholds skip GNRMD sooner


def _mean(values: List[float]) -> float:
    return sum(values) / len(values)


def calibrate(solver, pose: Sequence[float], repeats: int = 21,
              batch: int = 100) -> Tuple[float, float]:
    """
    Return (seconds per step, seconds per factorization) of ``solver``, medians of timings.

    A step is a residual evaluation plus an update (eq. 16); a factorization computes J+
    (eq. 10). Each is timed over ``batch`` calls into the compiled kernel, less the time of a
    call that does almost nothing (the dispatch from Python, which the solver's loop does not
    pay per step).
    """
    engine = Engine(solver.geometry)  # its own state: the solver's carried C is untouched
    engine.pose[:] = pose
    engine.pseudoinverse()
    clock = time.perf_counter
    calls = 1.0 / batch
    steps = []
    factorizations = []
    for _ in range(repeats):
        start = clock()
        for _ in range(batch):
            engine.in_workspace()
        empty = clock() - start
        start = clock()
        for _ in range(batch):
            engine.trial_step()
        steps.append((clock() - start - empty) * calls)
        start = clock()
        for _ in range(batch):
            engine.pseudoinverse()
        factorizations.append((clock() - start - empty) * calls)
    floor = 1e-9  # a cost is never zero, even when the subtraction of noise says so
    return (max(statistics.median(steps), floor),
            max(statistics.median(factorizations), floor))


class ThresholdTuner:
    """
    Hill-climbing over a log grid of thresholds, driven by the cycles' solve times.

    :param initial_m: the starting threshold (snapped to the grid).
    :param window: cycles per measurement.
    :raises ValueError: naming the argument.
    """

    def __init__(self, initial_m: float, window: int = WINDOW) -> None:
        if not (math.isfinite(initial_m) and initial_m > 0.0):
            raise ValueError(f'initial_m: must be a finite value > 0, got {initial_m!r}')
        if window < 10:
            raise ValueError(f'window: must be >= 10 cycles, got {window!r}')
        steps = int(round(math.log(GRID_MAX_M / GRID_MIN_M, GRID_FACTOR)))
        self.grid = [GRID_MIN_M * GRID_FACTOR ** k for k in range(steps + 1)]
        clipped = min(max(initial_m, GRID_MIN_M), GRID_MAX_M)
        self._index = min(range(len(self.grid)),
                          key=lambda k: abs(math.log(self.grid[k] / clipped)))
        self.window = window
        self._probe: Optional[int] = None  # the grid index being timed, None = current
        self._plan: List[int] = []
        self._times: List[float] = []
        self._current: List[float] = []  # window means at the chosen threshold
        self._scores: dict = {}
        self._moved = True  # start climbing at once
        self.moves = 0

    @property
    def threshold_m(self) -> float:
        """Return the threshold to use for the next cycle, m."""
        index = self._index if self._probe is None else self._probe
        return self.grid[index]

    @property
    def best_m(self) -> float:
        """Return the threshold the tuner currently settles on, m."""
        return self.grid[self._index]

    def record(self, cost_s: float) -> None:
        """Add the (estimated) solve time of one cycle solved with :attr:`threshold_m`."""
        self._times.append(cost_s)
        if len(self._times) < self.window:
            return
        score = _mean(self._times)
        self._times = []
        if self._probe is None:
            self._current.append(score)
            # Right after a move, probe again at once: climb fast, then settle.
            if len(self._current) >= (1 if self._moved else EXPLOIT):
                self._plan = [k for k in (self._index + 1, self._index - 1)
                              if 0 <= k < len(self.grid)]
        else:
            self._scores[self._probe] = score
        if self._plan:
            self._probe = self._plan.pop(0)
            return
        if self._probe is None:
            return
        self._probe = None
        reference = _mean(self._current)
        up = self._scores.get(self._index + 1, math.inf)
        down = self._scores.get(self._index - 1, math.inf)
        self._moved = True
        if down < MARGIN * reference and down < up:
            self._index -= 1
        elif up <= TIE * reference:
            self._index += 1
        else:
            self._moved = False
        self.moves += self._moved
        self._scores = {}
        self._current = []


def work_s(step_costs: Tuple[float, float], iterations: int, factorizations: int) -> float:
    """Return a cycle's estimated solve time, s: its work at :func:`calibrate`'s costs."""
    per_step, per_factorization = step_costs
    return iterations * per_step + factorizations * per_factorization


class AutoThreshold:
    """
    The tuner driving one solver's threshold: the loop of ``solver.auto_threshold``.

    After each cycle, :meth:`record` scores its work and sets the solver's threshold to the
    tuner's for the next one. The node's pipeline, the bench and the tests all run this loop.

    :param solver: an :class:`~.solvers.FKSolver` (its ``threshold_m`` is set).
    :param step_costs: (s per step, s per factorization); None: :func:`calibrate` them.
    :param initial_m: the starting threshold; None: the solver's.
    """

    def __init__(self, solver, step_costs: Optional[Tuple[float, float]] = None,
                 initial_m: Optional[float] = None, window: int = WINDOW) -> None:
        self._solver = solver
        self.step_costs = step_costs if step_costs is not None else calibrate(
            solver, solver.geometry.workspace_centre)
        self.tuner = ThresholdTuner(solver.threshold_m if initial_m is None else initial_m,
                                    window)
        solver.threshold_m = self.tuner.threshold_m

    def record(self, iterations: int, factorizations: int) -> float:
        """Feed the tuner one cycle's work; apply its threshold; return the work, s."""
        cost = work_s(self.step_costs, iterations, factorizations)
        self.tuner.record(cost)
        threshold = self.tuner.threshold_m
        if threshold != self._solver.threshold_m:
            self._solver.threshold_m = threshold
        return cost
