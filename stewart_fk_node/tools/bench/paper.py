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
The paper's tables (Section IV): accuracy, cold starts (Table 3), thresholds (4), peers (5).

Every timing is per solve cycle (``time.perf_counter_ns`` around one ``solve`` call), from runs
made here and now; methods are interleaved cycle by cycle so that machine noise hits them alike,
and reported as medians and p99 with ratios to our solver.
"""

from __future__ import annotations

import math
import random
import time
from typing import Callable, Dict, NamedTuple, Sequence, Tuple

import numpy as np
from scipy.optimize import root

from .report import table
from ...core import FKSolver, inverse_kinematics, jacobian, Method, solve_once
from ...core.geometry import Geometry, POSE_NAMES
from ...core.trajectories import sample, START_HEAVE_M
from ...guess.network import load_initial_guess

RATE_HZ = 500.0
THRESHOLDS_M = (1e-5, 5e-5, 1e-4, 5e-4, 1e-3)
TOLERANCE_M = 1e-8
# The paper's method exactly: no predictor, C renewed by the monitor (18) only, C = J+(P_eps).
PAPER_OPTIONS = {'predictor': False, 'renew_ratio': 1.0, 'c_at_handover': True}


def spread_us(values_ns: Sequence[float]) -> Tuple[str, str]:
    """Return the median and the p99 of times in ns as two table cells in us."""
    t = np.asarray(values_ns, dtype=float) / 1e3
    return f'{np.median(t):.2f}', f'{np.percentile(t, 99):.2f}'


def bundled_network(geometry: Geometry):
    """Return the bundled network's guess for ``geometry``; :raises RuntimeError: if none."""
    guess, note = load_initial_guess('', geometry)
    if guess is None:
        raise RuntimeError(f'the bench needs the bundled network: {note}')
    return guess


def motion(geometry: Geometry, name: str, seconds: float) -> np.ndarray:
    """Return the displacements of trajectory ``name`` at :data:`RATE_HZ` for ``seconds``."""
    return sample(name, geometry, np.arange(0.0, seconds, 1.0 / RATE_HZ))[0]


class _Scipy:
    """scipy.optimize.root (hybr, analytic Jacobian), warm-started from the previous pose."""

    def __init__(self, geometry: Geometry) -> None:
        self._geometry = geometry
        self._pose = np.array(geometry.workspace_centre)

    def solve(self, displacements: Sequence[float]) -> _Result:
        target = np.asarray(displacements, dtype=float)
        geometry = self._geometry
        sol = root(lambda p: inverse_kinematics(geometry, p) - target, self._pose,
                   jac=lambda p: jacobian(geometry, p), method='hybr', options={'xtol': 1e-13})
        residual = float(np.max(np.abs(inverse_kinematics(geometry, sol.x) - target)))
        ok = bool(sol.success) and residual < TOLERANCE_M
        if ok:
            self._pose = sol.x
        return _Result(ok, int(sol.nfev))


class _Result(NamedTuple):
    success: bool
    iterations: int  # function evaluations
    simplified_iterations: int = 0


class Timed(NamedTuple):
    """One method's cycles in :func:`compare_stream`: times (us) and means per cycle."""

    median_us: float
    p99_us: float
    iterations: float
    simplified: float
    failures: int


def compare_stream(inputs: np.ndarray, makers: Dict[str, Callable[[], object]], rounds: int,
                   warmup: int = 5) -> Dict[str, Timed]:
    """
    Run each solver over the whole stream, ``rounds`` times, interleaved cycle by cycle.

    Every method solves cycle k before any solves cycle k + 1, in a new random order each
    cycle, so a change in the machine's speed, and the cold caches after a heavier method, hit
    all methods alike: run one method's whole stream after another's and the medians differ
    between rounds by more than the methods do; a fixed rotation would make one method always
    follow scipy and pay for its cold caches. The first ``warmup`` cycles (the cold start) are
    not timed.
    """
    # Rows of a float64 array, as the node's reader hands the solver its input.
    stream = list(np.array(inputs, dtype=float))
    got: Dict[str, list] = {name: [] for name in makers}
    clock = time.perf_counter_ns
    shuffle = random.Random(0).shuffle
    for _ in range(rounds):
        solvers = {name: make() for name, make in makers.items()}
        for solver in solvers.values():
            for displacements in stream[:warmup]:
                solver.solve(displacements)
        order = list(makers)
        for displacements in stream[warmup:]:
            shuffle(order)
            for name in order:
                start = clock()
                result = solvers[name].solve(displacements)
                got[name].append((clock() - start, result.iterations,
                                  result.simplified_iterations, not result.success))
    out = {}
    for name, cycles in got.items():
        t, iterations, simplified, failed = (np.array(column, dtype=float)
                                             for column in zip(*cycles))
        out[name] = Timed(float(np.median(t)) / 1e3, float(np.percentile(t, 99)) / 1e3,
                          float(iterations.mean()), float(simplified.mean()), int(failed.sum()))
    return out


def accuracy_section(geometry: Geometry, count: int, seed: int) -> str:
    """Section IV.A: random workspace poses, cold solves, max error per axis."""
    poses = geometry.random_poses(count, np.random.default_rng(seed))
    # The paper sets the threshold equal to the permissible error for this test.
    results = [solve_once(geometry, disp, threshold_m=TOLERANCE_M, tolerance_m=TOLERANCE_M)
               for disp in inverse_kinematics(geometry, poses)]
    failures = sum(not result.success for result in results)
    worst = np.abs(np.array([result.pose for result in results]) - poses).max(axis=0)
    paper = {'roll': '1.58e-6 deg', 'heave': '7.86e-7 cm'}
    rows = [[name, f'{math.degrees(worst[i]):.3g} deg' if i < 3 else f'{worst[i] * 100:.3g} cm',
             paper.get(name, '')] for i, name in enumerate(POSE_NAMES)]
    return table(f'Section IV.A: {count} random workspace poses, cold start, tolerance '
                 f'{TOLERANCE_M:g} m (failures: {failures})',
                 ['axis', 'max error (ours)', 'paper'], rows)


def table3_section(geometry: Geometry, count: int, seed: int, rounds: int) -> str:
    """
    Table 3 analog: GNRMD from the home pose vs the deviation-driven cold starts.

    One FKSolver.solve call per pose, the starts interleaved pose by pose (the compiled cold
    start's own cost, without the call from Python, is :func:`.costs.cold_floor_section`'s).
    """
    inputs = inverse_kinematics(geometry, geometry.random_poses(count,
                                                                np.random.default_rng(seed)))
    guess = bundled_network(geometry)

    def cold(method, start=None, network=None):
        return lambda: FKSolver(geometry, method=method, warm_start=False, start_pose=start,
                                tolerance_m=TOLERANCE_M, max_iterations=50,
                                initial_guess=network)

    home = 'GNRMD from home P = 0'
    centre = 'deviation-driven from the workspace centre'
    network = 'deviation-driven from the network guess'
    stats = compare_stream(inputs, {
        home: cold(Method.GNRMD, np.zeros(6)), centre: cold(Method.DEVIATION_DRIVEN),
        network: cold(Method.DEVIATION_DRIVEN, network=guess)}, rounds)
    paper = {home: '3.652 / 3.387 ms (1.00x)', network: '2.028 / 2.715 ms (0.80x)'}
    rows = [[name, f'{s.iterations:.3f}', f'{s.median_us:.1f}', f'{s.p99_us:.1f}',
             f'{s.median_us / stats[centre].median_us:.2f}x', s.failures, paper.get(name, '')]
            for name, s in stats.items()]
    return table(f'Table 3 analog: {count} random poses x {rounds} rounds, cold starts, '
                 f'tolerance {TOLERANCE_M:g} m, one FKSolver.solve call per pose',
                 ['method', 'mean iterations', 'median us', 'p99 us', 'x centre', 'failures',
                  'paper (iterations / time)'], rows)


def table4_section(geometry: Geometry, seconds: float, rounds: int) -> str:
    """Table 4 analog: thresholds on the Section IV.B motion (actuators 1 and 3)."""
    inputs = motion(geometry, 'actuators_1_3', seconds)
    makers = {}
    for th in THRESHOLDS_M:
        makers[f'{th:g}'] = lambda th=th: FKSolver(geometry, threshold_m=th)
        makers[f'{th:g} (paper)'] = lambda th=th: FKSolver(geometry, threshold_m=th,
                                                           **PAPER_OPTIONS)
    stats = compare_stream(inputs, makers, rounds)
    # The paper's thresholds 0.001 ... 0.1 are in cm.
    paper = {'1e-05': '1.830/0.845, 1.352 ms', '5e-05': '1.895/0.979, 1.297 ms',
             '0.0001': '1.997/1.169, 1.273 ms', '0.0005': '3.643/3.642, 1.557 ms',
             '0.001': '3.643/3.642, 1.557 ms'}
    rows = [[name, f'{s.iterations:.3f} / {s.simplified:.3f}', f'{s.median_us:.1f}',
             f'{s.p99_us:.1f}', s.failures, paper.get(name, '')] for name, s in stats.items()]
    return table(f'Table 4 analog: Section IV.B motion, {len(inputs)} cycles at '
                 f'{RATE_HZ:g} Hz x {rounds} rounds, tolerance {TOLERANCE_M:g} m '
                 '(the "paper" rows: the method of the paper exactly)',
                 ['threshold m', 'iterations total / simplified', 'median us', 'p99 us',
                  'failures', 'paper'], rows)


def table5_section(geometry: Geometry, trajectory: str, seconds: float, rounds: int,
                   with_scipy: bool) -> str:
    """Table 5 analog: peer methods on the same stream, same run, ratios to ours."""
    inputs = motion(geometry, trajectory, seconds)
    start = np.array([0.0, 0.0, 0.0, 0.0, 0.0, START_HEAVE_M])
    stats = compare_stream(inputs, {
        'ours (threshold 1e-3 m)': lambda: FKSolver(geometry, threshold_m=1e-3),
        'ours (default threshold 1e-4 m)': lambda: FKSolver(geometry),
        "the paper's deviation-driven method (1e-3 m)":
            lambda: FKSolver(geometry, threshold_m=1e-3, **PAPER_OPTIONS),
        'NR from previous pose': lambda: FKSolver(geometry, method=Method.NEWTON),
        'GNRMD from [0 0 0 0 0 0.2304]': lambda: FKSolver(
            geometry, method=Method.GNRMD, warm_start=False, start_pose=start),
        'third order (two-step Newton)': lambda: FKSolver(geometry, method=Method.THIRD_ORDER),
    }, rounds)
    if with_scipy:
        # On its own: interleaved, its long cycles leave the next method's caches cold (the
        # others' p99 grows); at its gap to them the machine's drift does not matter.
        stats.update(compare_stream(inputs, {
            'scipy.optimize.root hybr': lambda: _Scipy(geometry)}, rounds))
    ours = stats['ours (threshold 1e-3 m)'].median_us
    paper = {'NR from previous pose': '1.930, 1.847 ms',
             'GNRMD from [0 0 0 0 0 0.2304]': '2.565, 2.503 ms',
             'third order (two-step Newton)': '1.452, 2.197 ms'}
    rows = [[name, f'{s.iterations:.3f}', f'{s.median_us:.1f}', f'{s.p99_us:.1f}',
             f'{s.median_us / ours:.2f}x', s.failures, paper.get(name, '')]
            for name, s in stats.items()]
    return table(f'Table 5 analog on {trajectory}: {len(inputs)} cycles at {RATE_HZ:g} Hz x '
                 f'{rounds} rounds, tolerance {TOLERANCE_M:g} m (scipy: function '
                 'evaluations)',
                 ['method', 'mean iterations', 'median us', 'p99 us', 'median vs ours',
                  'failures', 'paper (iterations, time)'], rows)
