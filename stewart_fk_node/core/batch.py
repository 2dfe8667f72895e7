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
Many cycles in one compiled call: :meth:`FKSolver.solve_batch`.

Each row is one cycle, solved as :meth:`FKSolver.solve` solves it (the warm cycle, then the
cold start after a failure, with the state carried from row to row), but with no Python
between the rows; each row's solve time is read inside the compiled loop, so it is the
method's own cost (what the paper's Table 3 times), not that of a Python call.
"""

from __future__ import annotations

import time
from typing import NamedTuple, Tuple

import numpy as np

from . import _batch
from .arrays import PoseRows, RowCounts, RowFlags, RowValues
from .cold_start import SOURCE_CENTRE, SOURCE_NETWORK
from .results import StartSource, Status, STATUS_CODES

# Columns of the compiled loop's integer output (_batch.pyx writes the same).
_CODE, _GNRMD, _SIMPLIFIED, _FACTORIZATIONS, _COLD, _SOURCE = range(6)
_PREVIOUS = -1  # _SOURCE of a row solved from P_pre (cold_start.SOURCE_* otherwise)
_INVALID = -2   # _SOURCE of a row not solved (invalid input)
_GUESSES = {_PREVIOUS: StartSource.PREVIOUS, SOURCE_NETWORK: StartSource.NETWORK,
            SOURCE_CENTRE: StartSource.CENTRE, _INVALID: StartSource.NONE}


class BatchResult(NamedTuple):
    """
    The cycles of :meth:`FKSolver.solve_batch`, one row each, in :class:`FKResult`'s terms.

    :ivar pose: (m, 6) roll, pitch, yaw (rad), x, y, z (m): the solution, or the last
        iterate where ``status`` is not converged (the start pose for invalid input).
    :ivar status: m :class:`Status`.
    :ivar iterations: (m,) steps taken; ``gnrmd_iterations`` and ``simplified_iterations``
        the two kinds, ``factorizations`` the pseudoinverses computed.
    :ivar residual_max_m: (m,) max |F_i| at the pose, m (inf for invalid input).
    :ivar cold_start: (m,) whether the row was solved from a guess.
    :ivar guess: m :class:`StartSource` (NONE for invalid input).
    :ivar solve_time_s: (m,) each row's solve time, s.
    """

    pose: PoseRows
    status: Tuple[Status, ...]
    iterations: RowCounts
    gnrmd_iterations: RowCounts
    simplified_iterations: RowCounts
    factorizations: RowCounts
    residual_max_m: RowValues
    cold_start: RowFlags
    guess: Tuple[str, ...]
    solve_time_s: RowValues

    @property
    def success(self) -> RowFlags:
        """(m,) whether each row converged within the tolerance and the workspace."""
        return np.array([status is Status.CONVERGED for status in self.status], dtype=bool)


def solve_batch(solver, values) -> BatchResult:
    """
    Solve each row of ``values`` (m, n) as one cycle of ``solver``; see :class:`BatchResult`.

    With a compiled network, or none, the rows are solved in one compiled call; a guess
    called from Python (onnxruntime) makes it a loop over :meth:`FKSolver.solve`.

    :raises ValueError: ``values`` not of shape (m, n) for the solver's n legs.
    """
    rows = np.array(values, dtype=np.float64, order='C', ndmin=2)
    n = solver.geometry.n_legs
    if rows.ndim != 2 or rows.shape[1] != n:
        raise ValueError(f'values: expected shape (m, {n}), got {np.shape(values)}')
    arrays = solver.cold_arrays
    if arrays is None:
        return _from_results(solver, rows)
    m = rows.shape[0]
    poses = np.zeros((m, 6))
    counts = np.zeros((m, 6), dtype=np.int64)
    worst = np.zeros(m)
    times_ns = np.zeros(m, dtype=np.int64)
    k = solver.kernel_arrays
    _batch.rows(k.legs, k.vectors, k.settings, rows, k.order, k.cols, k.jac, k.work,
                arrays.net, arrays.start, arrays.warm_start, poses, counts, worst, times_ns)
    return BatchResult(
        pose=poses, status=tuple(STATUS_CODES[c][0] for c in counts[:, _CODE].tolist()),
        iterations=counts[:, _GNRMD] + counts[:, _SIMPLIFIED],
        gnrmd_iterations=counts[:, _GNRMD].copy(),
        simplified_iterations=counts[:, _SIMPLIFIED].copy(),
        factorizations=counts[:, _FACTORIZATIONS].copy(), residual_max_m=worst,
        cold_start=counts[:, _COLD] != 0,
        guess=tuple(_GUESSES[s] for s in counts[:, _SOURCE].tolist()),
        solve_time_s=times_ns * 1e-9)


def _from_results(solver, rows: np.ndarray) -> BatchResult:
    """Solve the rows one :meth:`FKSolver.solve` call each (a guess called from Python)."""
    results = []
    times = []
    clock = time.perf_counter_ns
    for values in rows:
        began = clock()
        results.append(solver.solve(values))
        times.append(clock() - began)
    return batch_of(results, np.array(times) * 1e-9)


def batch_of(results, solve_time_s) -> BatchResult:
    """Return FKResults (and their solve times, s) as one :class:`BatchResult`."""
    results = list(results)

    def column(name, dtype):
        return np.array([getattr(r, name) for r in results], dtype=dtype)

    return BatchResult(
        pose=np.array([r.pose for r in results], dtype=float).reshape(len(results), 6),
        status=tuple(r.status for r in results), iterations=column('iterations', np.int64),
        gnrmd_iterations=column('gnrmd_iterations', np.int64),
        simplified_iterations=column('simplified_iterations', np.int64),
        factorizations=column('factorizations', np.int64),
        residual_max_m=column('residual_max_m', float), cold_start=column('cold_start', bool),
        guess=tuple(r.guess for r in results),
        solve_time_s=np.asarray(solve_time_s, dtype=float))
