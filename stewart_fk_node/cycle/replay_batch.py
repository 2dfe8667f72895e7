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
Many serialized JointStates through the node's compiled cycle in one call.

For a caller that has the messages at hand (the replay reads a bag): each message is the
node's compiled cycle, unchanged, and the loop around it is compiled too, so the code and
the arrays stay in the caches from one message to the next and no Python runs between
them. The loop stops where Python must take over, exactly where :meth:`SerializedCycle.run`
hands over: before a message that is not the armed layout, and after one that was not a
converged warm cycle (a cold start, a failure, bad input), whose counts need the solver's
state as that message left it. Not with the threshold tuner (it sets the threshold in
Python after every cycle).
"""

from __future__ import annotations

from typing import Any, Callable, List, NamedTuple, Sequence, Tuple

import numpy as np

from .fast_path import CycleKind, CycleRun, RUN_MISS, RUN_WRITTEN, SerializedCycle
from .outputs import RATES_BAD
from ..core import cold_start, kernel

# Columns of the loop's integer answers per message, then of its float answers
# (CompiledCycle.run_batch writes them in this order).
(_CODE, _GNRMD, _SIMPLIFIED, _FACTORIZATIONS, _STAMP, _SOLVE_NS, _RATES, _BY_NODE,
 _VELOCITY_COUNT, _VELOCITY_AT, _COLD_CODE, _COLD_GNRMD, _COLD_SIMPLIFIED,
 _COLD_FACTORIZATIONS, _COLD_SOURCE, _COLD_BUDGET, _INTS) = range(17)
_WORST, _TOTAL, _CONDITION, _COLD_WORST, _COLD_TOTAL, _COLD_CONDITION, _FLOATS = range(7)


class BatchRun(NamedTuple):
    """
    What :meth:`CycleBatch.run` did with the messages it was given, from the first.

    :ivar count: how many were run on the compiled path; messages ``count`` on were not.
    :ivar last: the :class:`~.fast_path.CycleRun` of message ``count - 1`` (the earlier
        ones are all :data:`~.fast_path.RUN_WRITTEN`); :data:`~.fast_path.RUN_MISS` with
        ``count`` 0.
    :ivar missed: message ``count`` is not the armed layout: it takes the general way.
    """

    count: int
    last: CycleRun
    missed: bool


class CycleBatch:
    """
    The messages of a :class:`~.fast_path.SerializedCycle` many at a time (see the module).

    :param cycle: the serialized cycle whose arming, arrays and pipeline it uses.
    :param size: the most messages in one compiled call.
    """

    def __init__(self, cycle: SerializedCycle, size: int = 64) -> None:
        if size < 1:
            raise ValueError(f'size: must be >= 1, got {size!r}')
        self._cycle = cycle
        self._pipeline = cycle.pipeline
        self.size = size
        slots = cycle.plan.slots.shape[0]
        self._out = np.zeros(size * cycle.plan.buffer.size, dtype=np.uint8)
        self._placed = np.zeros((size, slots), dtype=np.int64)
        self._sizes = np.zeros((size, slots), dtype=np.int64)
        self._ints = np.zeros((size, _INTS), dtype=np.int64)
        self._floats = np.zeros((size, _FLOATS))
        self._view = memoryview(self._out)
        self._placed_rows: List[List[int]] = []
        self._size_rows: List[List[int]] = []

    def run(self, raws: Sequence[bytes], receipts: Sequence[int]) -> BatchRun:
        """
        Run messages ``raws`` (at most :attr:`size`) with their receipt times (ns, or -1).

        Each message run is counted in the pipeline as :meth:`SerializedCycle.run` counts
        it; read the bytes of message k's outputs with :meth:`written_to`.
        """
        armed = self._cycle.armed_layout()
        if armed is None or not raws:
            return BatchRun(0, RUN_MISS, bool(raws))
        m = len(raws)
        lengths = np.fromiter(map(len, raws), dtype=np.int64, count=m)
        ends = np.cumsum(lengths)
        bounds = np.empty((m, 2), dtype=np.int64)
        bounds[:, 1] = ends
        bounds[:, 0] = ends - lengths
        count = self._cycle.compiled.run_batch(
            b''.join(raws), bounds, np.asarray(receipts, dtype=np.int64), self._out,
            self._placed, self._sizes, self._ints, self._floats)
        if count == 0:
            return BatchRun(0, RUN_MISS, True)
        self._placed_rows = self._placed[:count].tolist()
        self._size_rows = self._sizes[:count].tolist()
        if count > 1:  # all but the last: converged warm cycles, counted in one call
            ints = self._ints[:count - 1].T
            floats = self._floats[:count - 1].T
            self._pipeline.take_converged(
                ints[_STAMP].tolist(), ints[_BY_NODE].tolist(),
                int(np.count_nonzero(ints[_RATES] == RATES_BAD)), ints[_GNRMD].tolist(),
                ints[_SIMPLIFIED].tolist(), ints[_FACTORIZATIONS].tolist(),
                floats[_WORST].tolist(), floats[_CONDITION].tolist(),
                (ints[_SOLVE_NS] * 1e-9).tolist())
        last = self._ints[count - 1].tolist()
        run = self._last(raws[count - 1], last, self._floats[count - 1].tolist())
        return BatchRun(count, run, count < m and last[_CODE] == kernel.CONVERGED)

    def _last(self, raw: bytes, i: List[int], f: List[float]) -> CycleRun:
        """Count the last message run and say what it was, as SerializedCycle.run does."""
        self._cycle.by_node = i[_BY_NODE]
        result = (i[_CODE], f[_WORST], f[_TOTAL], f[_CONDITION], i[_GNRMD], i[_SIMPLIFIED],
                  i[_FACTORIZATIONS])
        cold_out = (i[_COLD_CODE], f[_COLD_WORST], f[_COLD_TOTAL], f[_COLD_CONDITION],
                    i[_COLD_GNRMD], i[_COLD_SIMPLIFIED], i[_COLD_FACTORIZATIONS],
                    i[_COLD_SOURCE], i[_COLD_BUDGET])
        if cold_out[0] == cold_start.NOT_RUN:
            cold_out = None
        cycle = self._pipeline.take_kernel_result(result, i[_STAMP], i[_SOLVE_NS] * 1e-9,
                                                  i[_BY_NODE], i[_RATES] == RATES_BAD,
                                                  cold_out)
        if cycle is None:
            return RUN_WRITTEN
        count, at = i[_VELOCITY_COUNT], i[_VELOCITY_AT]
        velocities = np.frombuffer(raw, '<f8', count, at).tolist() if count else []
        return CycleRun(CycleKind.SOLVED, cycle, i[_STAMP], velocities)

    def written_to(self, k: int, targets: List[Tuple[int, Any]]) -> List[Tuple[Any, memoryview]]:
        """
        Return (target, bytes) of each of ``targets``' slots message k wrote, in order.

        The bytes are a view valid until the next :meth:`run`.
        """
        placed = self._placed_rows[k]
        sizes = self._size_rows[k]
        view = self._view
        return [(target, view[placed[slot]:placed[slot] + sizes[slot]])
                for slot, target in targets if sizes[slot]]

    def write(self, count: int, timestamps: Sequence[int], targets: List[Tuple[int, Any]],
              write: Callable[[Any, int, memoryview], None]) -> None:
        """
        Hand each slot the last run's first ``count`` messages wrote to ``write``.

        As ``write(target, timestamps[k], bytes)``, in order (``targets`` as for
        :meth:`written_to`; ``write``: a bag writer's).
        """
        view = self._view
        for k in range(count):
            placed = self._placed_rows[k]
            sizes = self._size_rows[k]
            timestamp = timestamps[k]
            for slot, target in targets:
                size = sizes[slot]
                if size:
                    write(target, timestamp, view[placed[slot]:placed[slot] + size])
