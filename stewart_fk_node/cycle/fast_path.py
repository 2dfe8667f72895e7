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
The node's steady state in one compiled call: serialized JointState in, every output out.

At 500 Hz every message meets cold caches, and each Python call then costs microseconds: the
CDR decoding, the solver's result objects, the quaternion and the CDR encoding cost several
times the warm cycle itself per message in the node's callback. While a driver
sends the same names in the same layout and the solver is warm, :class:`CompiledCycle`
(``_fast_path.pyx``) does all of it in one call into C: it reads the positions into the
solver's input buffer, runs the solver's own warm cycle (the kernel's, not a copy) and writes
the pose and every other wanted output into their slots (:mod:`.outputs`). Anything else
(the first message, other names, a malformed message, a failed warm cycle) goes the general
way: :class:`cdr.JointStateReader` and :meth:`FKPipeline.process`, or the pipeline's own
handling of a kernel result (:meth:`FKPipeline.take_kernel_result`).
"""

from __future__ import annotations

from collections import namedtuple
import enum
import sys
from typing import NamedTuple, Optional, Sequence, Tuple

import numpy as np

from ._fast_path import CompiledCycle
from .outputs import OutputPlan, RATES_BAD
from ..core import cold_start, estimates
from ..core.cold_start import ColdArrays
from ..core.kernel import KernelArrays
from ..pipeline import Cycle, FKPipeline
from ..pipeline.stamps import STAMP_HEADER, STAMP_RECEIPT
from ..wire import cdr

# The result's code when the bytes are not the armed layout: nothing was read
# or changed. Otherwise the first value is a kernel code.
MISS = -1
# cold_flags: go on to the cold start in the same call (the network is compiled, or none);
# a cold solution becomes P_pre (FKSolver.warm_start).
COLD_HERE, WARM_START = range(2)

# The compiled cycle copies the CDR's little-endian doubles as they are: never armed elsewhere.
_LITTLE_ENDIAN_HOST = sys.byteorder == 'little'


class CycleAnswer(NamedTuple):
    """
    What :meth:`CompiledCycle.run` returns, by name, in its order.

    :ivar result: the warm cycle's (:class:`KernelResult` fields); code
        :data:`MISS` when the bytes are not the armed layout (nothing read or changed).
    :ivar stamp_ns: the outputs' stamp, ns.
    :ivar solve_ns: the time in the warm cycle, ns.
    :ivar rates: an outputs.RATES_* code: RATES_BAD is counted, and the twist then comes
        from the poses.
    :ivar by_node: 1 when the stamp is the receipt time, else 0.
    :ivar velocity_count: the velocities in the message.
    :ivar velocity_at: where they start in it.
    :ivar cold_out: ``_cold_start.after_warm``'s result when the cold start ran in the call
        (converged: the outputs are written), else None.
    """

    result: tuple
    stamp_ns: int
    solve_ns: int
    rates: int
    by_node: int
    velocity_count: int
    velocity_at: int
    cold_out: tuple


# The arrays of a CompiledCycle, in its order: the outputs' and the pipeline's, then the
# solver's (KernelArrays, then what a cold start takes: ColdArrays).
CycleArrays = namedtuple('CycleArrays', (
    'buffer', 'slots', 'control', 'per_leg', 'numbers', 'keys', 'key_offsets', 'marker_offsets',
    'est', 'track', 'stamps') + KernelArrays._fields
    + ('net', 'start_pose', 'cold_flags'))


def _cold_arrays(arrays: Optional[ColdArrays]) -> tuple:
    """Return (net, start_pose, cold_flags) of the compiled call from the solver's arrays."""
    flags = np.zeros(2, dtype=np.int64)
    if arrays is None:  # the guess runs in Python: every cold start goes back to the solver
        return cold_start.NO_NETWORK, np.zeros(6), flags
    flags[COLD_HERE] = 1
    flags[WARM_START] = int(arrays.warm_start)
    return arrays.net, arrays.start, flags


def names_pattern(names_bytes: bytes, names_at: int) -> np.ndarray:
    """
    Return the bytes of a names sequence to match, -1 where CDR pads (int16).

    Serializers need not clear the padding between strings (Fast CDR leaves what its buffer
    held), so two messages with the same names can differ there.

    :param names_bytes: from the sequence's count to the last name's NUL.
    :param names_at: where they start in the message (alignment counts from byte 4).
    """
    pattern = np.frombuffer(names_bytes, dtype=np.uint8).astype(np.int16)
    count = int.from_bytes(names_bytes[:4], 'little')
    pos = 4
    for _ in range(count):
        while (names_at + pos - 4) % 4:
            pattern[pos] = -1
            pos += 1
        pos += 4 + int.from_bytes(names_bytes[pos:pos + 4], 'little')
    return pattern


class CycleKind(enum.Enum):
    """What :meth:`SerializedCycle.run` did with one message (:attr:`CycleRun.kind`)."""

    WRITTEN = 'written'  # the plan's slots hold every output of the message
    SOLVED = 'solved'    # read, and solved past a failed warm cycle: publish the Cycle
    MISS = 'miss'        # not the armed layout, nothing read: decode it the general way


class CycleRun(NamedTuple):
    """
    What :meth:`SerializedCycle.run` did with one message.

    :ivar kind: :class:`CycleKind`.
    :ivar cycle: the :class:`Cycle` (publish its outputs when ``cycle.success``), SOLVED only.
    :ivar stamp_ns: the stamp of its outputs, ns, SOLVED only.
    :ivar velocities: the message's velocities in its order, SOLVED only.
    """

    kind: CycleKind
    cycle: Optional[Cycle] = None
    stamp_ns: int = 0
    velocities: Sequence[float] = ()


RUN_WRITTEN = CycleRun(CycleKind.WRITTEN)
RUN_MISS = CycleRun(CycleKind.MISS)


class SerializedCycle:
    """
    The node's per-message path for serialized JointState (see the module).

    :meth:`run` takes the compiled path once :meth:`arm` has seen a message whose names the
    pipeline matched, and while the pipeline's leg order is the one made from those names
    (else it answers :data:`RUN_MISS`); :meth:`arm` after every message that went the
    general way keeps it armed for the names in force.

    :param pipeline: the pipeline that owns the solver, the track and the statistics.
    :param reader: the reader of the general way (its cached layout is what gets armed).
    :param plan: the outputs' slots (which are wanted is set on the plan).
    :param stamping: the stamp of the outputs, a stamps.STAMP_ code (``input.stamp``).
    :ivar by_node: whether the last message :meth:`run` read is stamped with its receipt
        time (1 or 0).
    :ivar arrays: what the compiled call works on (:class:`CycleArrays`).
    :ivar compiled: the :class:`CompiledCycle` on them.
    """

    def __init__(self, pipeline: FKPipeline, reader: cdr.JointStateReader,
                 plan: OutputPlan, stamping: int = STAMP_HEADER) -> None:
        self.pipeline = pipeline
        self.by_node = int(stamping == STAMP_RECEIPT)
        self._reader = reader
        self.plan = plan
        self._legs = pipeline.legs  # its order_version: read every message
        self._armed_version = -1  # the legs' order_version when armed
        self._names_bytes = b''
        n = pipeline.geometry.n_legs
        self.arrays = CycleArrays(
            plan.buffer, plan.slots, plan.control, plan.per_leg, plan.numbers, plan.keys,
            plan.key_offsets, plan.marker_offsets, estimates.estimate_array(n),
            pipeline.estimates.track, pipeline.estimates.track_stamps, *pipeline.kernel_arrays,
            *_cold_arrays(pipeline.cold_arrays))
        self.compiled = CompiledCycle(tuple(self.arrays), stamping)
        self.compiled.names = np.zeros(0, dtype=np.int16)
        self._take = pipeline.take_kernel_result

    @property
    def stamping(self) -> int:
        """Return the stamp of the outputs, a stamps.STAMP_ code (``input.stamp``)."""
        return self.compiled.stamping

    @property
    def armed(self) -> bool:
        """Whether :meth:`run` may take the compiled path."""
        return self.compiled.names_at >= 0

    def arm(self) -> None:
        """Arm for the reader's last names if the pipeline matched them, else disarm."""
        pipeline = self.pipeline
        names = self._legs.matched_names
        layout = self._reader.names_layout
        if (names is None or layout is None or layout.names != names
                or not _LITTLE_ENDIAN_HOST
                or len(names) != pipeline.geometry.n_legs):  # other joints: the general way
            self.compiled.names_at = -1
            self._armed_version = -1
        elif (self._legs.order_version != self._armed_version
              or layout.raw != self._names_bytes or layout.offset != self.compiled.names_at):
            self._armed_version = self._legs.order_version
            self._names_bytes = layout.raw
            self.compiled.names = names_pattern(layout.raw, layout.offset)
            self.compiled.names_at = layout.offset

    def armed_layout(self) -> Optional[Tuple[int, np.ndarray]]:
        """Return (where the names start, their pattern) while armed and current, else None."""
        compiled = self.compiled
        if compiled.names_at < 0 or self._legs.order_version != self._armed_version:
            return None
        return compiled.names_at, compiled.names

    def run(self, raw: bytes, receipt_ns: int = -1) -> CycleRun:
        """
        Solve one message if it has the armed layout.

        A converged cycle, warm or cold, is counted in the pipeline's statistics and its
        outputs are in the plan's slots (:data:`RUN_WRITTEN`); one that did not converge,
        or whose cold start the solver takes up in Python, is the pipeline's
        :class:`Cycle` (:attr:`CycleKind.SOLVED`).

        :param receipt_ns: the node's clock at its arrival (ns), for a stamp on arrival under
            /clock; -1: the compiled cycle reads the system's clock, the ROS clock then.
        """
        if self._legs.order_version != self._armed_version:
            return RUN_MISS  # the leg order was made again since arm(): not the armed bytes
        if raw.__class__ is not bytes:  # a bytearray or memoryview: what the call reads
            raw = bytes(raw)
        # CycleAnswer's fields, unpacked: the steady state reads them once each.
        (result, stamp_ns, solve_ns, rates, by_node, velocity_count, velocity_at,
         cold_out) = self.compiled.run(raw, receipt_ns)
        if result[0] == MISS:
            return RUN_MISS
        self.by_node = by_node
        cycle = self._take(result, stamp_ns, solve_ns * 1e-9, by_node, rates == RATES_BAD,
                           cold_out)
        if cycle is None:
            return RUN_WRITTEN
        velocities = (np.frombuffer(raw, '<f8', velocity_count, velocity_at).tolist()
                      if velocity_count else [])
        return CycleRun(CycleKind.SOLVED, cycle, stamp_ns, velocities)
