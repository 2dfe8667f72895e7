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
What a Python caller pays over the solve: FKSolver.solve per call against solve_batch.

The same solver configuration solves the same rows two ways, alternating round by round:
one ``FKSolver.solve`` call per row, timed with ``time.perf_counter_ns`` around the call
(the timer's own cost included), and inside one ``FKSolver.solve_batch`` call (each row's
time read inside the compiled loop: the solve's own cost). Warm: a smooth motion, each
cycle from the previous pose; cold: random poses, every cycle from the network's guess.
"""

from __future__ import annotations

import time
from typing import Dict, List

import numpy as np

from .report import table
from ...core import FKSolver, inverse_kinematics
from ...core.geometry import Geometry
from ...core.trajectories import sample
from ...guess.network import load_initial_guess


def _per_call(solver: FKSolver, rows: np.ndarray) -> List[float]:
    clock = time.perf_counter_ns
    solve = solver.solve
    times = []
    for row in rows:
        began = clock()
        solve(row)
        times.append(clock() - began)
    return times


def face_section(geometry: Geometry, seconds: float, count: int, rounds: int,
                 seed: int) -> str:
    """Tabulate solve() per call against solve_batch, warm and cold (see the module)."""
    guess, note = load_initial_guess('', geometry)
    warm_rows = np.ascontiguousarray(sample('eq23', geometry,
                                            np.arange(0.0, seconds, 1.0 / 500.0))[0])
    rng = np.random.default_rng(seed)
    cold_rows = np.ascontiguousarray(inverse_kinematics(geometry,
                                                        geometry.random_poses(count, rng)))
    cases = {'warm (eq. 23 at 500 Hz)': (warm_rows, True),
             'cold (random poses, the network guess)': (cold_rows, False)}
    times: Dict[str, Dict[str, list]] = {name: {'call': [], 'batch': []} for name in cases}
    for _ in range(rounds):
        for name, (rows, warm) in cases.items():
            for way in ('call', 'batch'):
                solver = FKSolver(geometry, warm_start=warm, initial_guess=guess)
                if way == 'batch':
                    solver.solve_batch(rows[:10])  # warm-up: caches, the first cold start
                    times[name][way] += (solver.solve_batch(rows).solve_time_s * 1e9).tolist()
                else:
                    _per_call(solver, rows[:10])
                    times[name][way] += _per_call(solver, rows)
    out = []
    for name, got in times.items():
        call = np.asarray(got['call']) / 1e3
        batch = np.asarray(got['batch']) / 1e3
        out.append([name, len(call), f'{np.median(call):.2f}', f'{np.percentile(call, 99):.2f}',
                    f'{np.median(batch):.2f}', f'{np.percentile(batch, 99):.2f}',
                    f'{np.median(call) / np.median(batch):.2f}x'])
    return table(f'FKSolver.solve per call against the same solves inside solve_batch, '
                 f'{rounds} alternating rounds' + (f' ({note})' if note else ''),
                 ['cycles', 'solves', 'solve() median us', 'solve() p99 us',
                  'batch median us', 'batch p99 us', 'solve() / batch'], out)
