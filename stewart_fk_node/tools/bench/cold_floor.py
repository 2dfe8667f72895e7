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
How much a network's guess can save a cold start: the floor of Table 3's ratio.

The network's cold start costs its guess plus the iterations after it. Begun from the same
guesses computed beforehand, the same cold start shows what a network that cost nothing
would leave: the iterations' share, which no faster network can go below. Each pose's three
cold starts run in turn in one compiled loop (``_batch.three_starts``: the cold start the
node and ``FKSolver.solve_batch`` run), so that they share the caches and the compiled code.
"""

from __future__ import annotations

import numpy as np

from .report import table
from ...core import cold_start, FKSolver, inverse_kinematics, kernel
from ...core._batch import three_starts
from ...core.geometry import Geometry
from ...guess.network import load_initial_guess

STARTS = ("the network's guess (compiled)",
          'the same guesses computed beforehand (a network that costs nothing)',
          'the workspace centre')
# out[start, pose]'s columns: time (ns), kernel code, steps, factorizations.
_TIME, _CODE, _STEPS, _FACTORIZATIONS = range(4)


def cold_floor_section(geometry: Geometry, count: int, seed: int, rounds: int,
                       tolerance_m: float) -> str:
    """Return the table of :data:`STARTS` on ``count`` random poses, ``rounds`` times each."""
    guess, note = load_initial_guess('', geometry)
    if guess is None:
        return f'Cold-start floor: {note}\n'
    solver = FKSolver(geometry, warm_start=False, tolerance_m=tolerance_m, max_iterations=50,
                      initial_guess=guess)
    arrays = solver.cold_arrays
    rng = np.random.default_rng(seed)
    rows = np.ascontiguousarray(inverse_kinematics(geometry, geometry.random_poses(count, rng)))
    guesses = np.zeros((count, 6))
    scratch = np.zeros(geometry.n_legs)
    for values, out in zip(rows, guesses):  # displacements: the network's own input
        cold_start.network_guess(arrays.net, values, out, scratch)
    k = solver.kernel_arrays
    out = np.zeros((rounds + 1, 3, count, 4), dtype=np.int64)
    for r in range(rounds + 1):  # round 0: the warm-up (compiled code, caches)
        three_starts(k.legs, k.vectors, k.settings, rows, k.order, k.cols, k.jac, k.work,
                     arrays.net, arrays.start, guesses, out[r])
    runs = np.concatenate(list(out[1:]), axis=1)  # (3, rounds * count, 4)
    medians = np.median(runs[:, :, _TIME], axis=1) / 1e3
    table_rows = [[name, f'{medians[i]:.2f}', f'{np.percentile(runs[i, :, _TIME], 99) / 1e3:.2f}',
                   f'{medians[i] / medians[2]:.2f}x', f'{runs[i, :, _STEPS].mean():.3f}',
                   f'{runs[i, :, _FACTORIZATIONS].mean():.3f}',
                   int(np.count_nonzero(runs[i, :, _CODE] != kernel.CONVERGED))]
                  for i, name in enumerate(STARTS)]
    return table(f'The floor of the cold-start ratio: {count} random poses x {rounds} rounds, '
                 f"tolerance {tolerance_m:g} m, each pose's three cold starts in turn in one "
                 'compiled loop', ['start', 'median us', 'p99 us', 'x centre', 'iterations',
                                   'factorizations', 'failures'], table_rows)
