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
CDR decoding, the solver's result objects, the quaternion and the CDR encoding cost ~60 us
of CPU per message in the node's callback, three times the warm cycle itself. While a driver
sends the same names in the same layout and the solver is warm, :func:`joint_state_cycle`
does all of it in one call into machine code: it reads the positions into the solver's input
buffer, runs the solver's own warm cycle (:func:`kernel.warm_cycle`, not a copy) and writes
the pose and every other wanted output into their slots (:mod:`.outputs`). Anything else
(the first message, other names, a malformed message, a failed warm cycle) goes the general
way: :class:`cdr.JointStateReader` and :meth:`FKPipeline.process`, or the pipeline's own
handling of a kernel result (:meth:`FKPipeline.take_kernel_result`).
"""

from __future__ import annotations

from collections import namedtuple
import sys
from typing import NamedTuple, Optional, Sequence, Tuple

from numba import njit, types
import numpy as np

from . import outputs
from .outputs import (COV, MARKERS, OutputPlan, POSE, RATES_BAD, SIZE, START, STATS, TF, TWIST,
                      WANT, WRITTEN)
from ..core import cold, estimates, kernel
from ..core.clock import monotonic_ns, realtime_ns
from ..core.cold_start import ColdArrays
from ..core.kernel import KernelArrays
from ..pipeline import Cycle, FKPipeline
from ..stamps import STAMP_AUTO, STAMP_HEADER, STAMP_RECEIPT
from ..wire import cdr

# joint_state_cycle's first value when the bytes are not the armed layout: nothing was read
# or changed. Otherwise the first value is a kernel code.
MISS = -1
# cold_flags: go on to the cold start in the same call (the network is compiled, or none);
# a cold solution becomes P_pre (FKSolver.warm_start).
COLD_HERE, WARM_START = range(2)

_BYTES = types.Bytes(types.uint8, 1, 'C', readonly=True)
# joint_state_cycle copies the CDR's little-endian doubles as they are: never armed elsewhere.
_LITTLE_ENDIAN_HOST = sys.byteorder == 'little'


@njit(types.uint32(_BYTES, types.int64), cache=True, nogil=True)
def _u32(raw, offset):
    return (np.uint32(raw[offset]) | (np.uint32(raw[offset + 1]) << 8)
            | (np.uint32(raw[offset + 2]) << 16) | (np.uint32(raw[offset + 3]) << 24))


@njit(types.UniTuple(types.int64, 3)(_BYTES, types.int64, types.int16[::1], types.int64),
      cache=True, nogil=True)
def _layout(raw, names_at, names, n):
    """
    Return (where the n positions start, the velocities' count, where they start) or -1s.

    Not -1 only for little-endian CDR with the bytes ``names`` at ``names_at`` (-1: a
    padding byte, any value), exactly n positions, and velocity and effort sequences that
    end inside the message.
    """
    size = len(raw)
    miss = (np.int64(-1), np.int64(-1), np.int64(-1))
    if size < 17 or raw[0] != 0 or raw[1] != 1 or names_at < 0:
        return miss
    offset = 16 + np.int64(_u32(raw, 12))  # after the frame_id
    offset += (-(offset - 4)) % 4
    n_bytes = names.shape[0]
    if offset != names_at or offset + n_bytes > size:
        return miss
    for k in range(n_bytes):
        if raw[offset + k] != names[k] and names[k] >= 0:
            return miss
    offset += n_bytes
    offset += (-(offset - 4)) % 4  # positions: count, then 8-aligned doubles
    if offset + 4 > size or np.int64(_u32(raw, offset)) != n:
        return miss
    start = offset + 4
    start += (-(start - 4)) % 8
    offset = start + 8 * n
    velocities = (np.int64(0), np.int64(0))
    for sequence in range(2):  # velocity, effort: their ends must lie inside the message
        if offset + 4 > size:
            return miss
        count = np.int64(_u32(raw, offset))
        offset += 4
        if count:
            offset += (-(offset - 4)) % 8
            if sequence == 0:
                velocities = (count, offset)
            offset += 8 * count
            if offset > size:
                return miss
    return start, velocities[0], velocities[1]


@njit(types.int64(_BYTES, types.int64, types.int64, types.int64[::1], types.float64[:, ::1],
                  types.float64[::1]), cache=True, nogil=True)
def _rates(raw, count, at, order, per_leg, numbers):
    """Read the velocities into ``per_leg[0]`` in leg order; return an outputs.RATES_* code."""
    n = order.shape[0]
    if count == 0:
        return outputs.RATES_NONE
    if count != n:
        return outputs.RATES_BAD
    scratch = numbers.view(np.uint8)
    for k in range(8 * n):
        scratch[k] = raw[at + k]
    for i in range(n):
        rate = numbers[order[i]]
        if not abs(rate) < np.inf:
            return outputs.RATES_BAD
        per_leg[0, i] = rate
    return outputs.RATES_VALID


# warm_cycle's result, as the kernel declares it (KernelResult names its fields).
_RESULT = kernel.warm_cycle.nopython_signatures[0].return_type
_I1 = types.int64[::1]
_F1 = types.float64[::1]
_F2 = types.float64[:, ::1]
_TEXT = types.Array(types.uint8, 1, 'C', readonly=True)


@njit(types.UniTuple(types.int64, 2)(_BYTES, types.int64, types.int64), cache=True,
      nogil=True)
def _stamp(raw, stamping, receipt_ns):
    """
    Return (the outputs' stamp in ns, 1 if it is the receipt time else 0) (``input.stamp``).

    The receipt time is ``receipt_ns`` when given (>= 0: the ROS clock under /clock), else
    CLOCK_REALTIME, the ROS clock without /clock.
    """
    if stamping == STAMP_AUTO:
        unstamped = True
        for k in range(4, 12):
            if raw[k] != 0:
                unstamped = False
                break
        by_node = unstamped
    else:
        by_node = stamping == STAMP_RECEIPT
    if by_node:
        return (receipt_ns if receipt_ns >= 0 else realtime_ns()), np.int64(1)
    sec = np.int64(np.int32(_u32(raw, 4)))
    return sec * 1_000_000_000 + np.int64(_u32(raw, 8)), np.int64(0)


class CycleAnswer(NamedTuple):
    """
    What :func:`joint_state_cycle` returns, by name, in its order.

    :ivar result: :func:`kernel.warm_cycle`'s (:class:`KernelResult` fields); code
        :data:`MISS` when the bytes are not the armed layout (nothing read or changed).
    :ivar stamp_ns: the outputs' stamp, ns.
    :ivar solve_ns: the time in the warm cycle, ns.
    :ivar rates: an outputs.RATES_* code: RATES_BAD is counted, and the twist then comes
        from the poses.
    :ivar by_node: 1 when the stamp is the receipt time, else 0.
    :ivar velocity_count: the velocities in the message.
    :ivar velocity_at: where they start in it.
    :ivar cold_out: :func:`cold.after_warm`'s result when the cold start ran in the call
        (converged: the outputs are written), else code :data:`cold.NOT_RUN`.
    """

    result: tuple
    stamp_ns: int
    solve_ns: int
    rates: int
    by_node: int
    velocity_count: int
    velocity_at: int
    cold_out: tuple


# The arrays joint_state_cycle takes after the message, in its order: the outputs' and the
# pipeline's, then the solver's (KernelArrays, then what a cold start takes: ColdArrays).
# The compiled call takes them one by one (a record crossing into numba costs twice as
# much); a test holds these names to its parameters.
CycleArrays = namedtuple('CycleArrays', (
    'buffer', 'slots', 'control', 'per_leg', 'numbers', 'keys', 'key_offsets', 'marker_offsets',
    'est', 'track', 'stamps') + KernelArrays._fields
    + ('net', 'start_pose', 'cold_flags'))


# cold.after_warm's result (its fields: cold_start.ColdStarts.cold_result); its code is
# cold.NOT_RUN when the call ran no cold start.
_COLD = cold.after_warm.nopython_signatures[0].return_type

_ANSWER = types.Tuple((_RESULT, types.int64, types.int64, types.int64, types.int64,
                       types.int64, types.int64, _COLD))


@njit(_ANSWER(
    _BYTES, types.int64, types.int64, types.int64, types.int16[::1], types.uint8[::1],
    types.int64[:, ::1], _I1, _F2, _F1, _TEXT, _I1, _I1, _F2, _F2, _I1, _F2, _F2, _F1, _F1,
    _I1, _F2, _F2, _F2, _F1, _F1, _I1), cache=True, nogil=True)
def joint_state_cycle(raw, stamping, receipt_ns, names_at, names, buffer, slots, control, per_leg,
                      numbers, keys, key_offsets, marker_offsets, est, track, stamps, legs,
                      vectors, settings, values, order, cols, jac, work, net, start_pose,
                      cold_flags):
    """
    Decode, solve warm and write every wanted output of one serialized JointState.

    The message must have the armed layout (see :func:`_layout`). Its outputs carry the
    stamp ``stamping`` (a stamps.STAMP_ code) chooses: its header's, or the receipt time
    (see :func:`_stamp`). Then the positions go into
    ``values`` (the solver's input buffer) and :func:`kernel.warm_cycle` runs on the solver's
    arrays (``legs`` ... ``work``). When it does not converge and ``cold_flags[COLD_HERE]``,
    the cold start follows in the same call (:func:`cold.after_warm` with ``net`` and
    ``start_pose``: :attr:`FKSolver.cold_arrays`). When either converges, the pose goes on
    the pipeline's ``track`` and into the pose slot, and the other wanted slots are written
    (:mod:`.outputs`: ``buffer`` ... ``marker_offsets``; ``est``: the estimator's J+).

    :return: a :class:`CycleAnswer` as a plain tuple.
    """
    for slot in range(slots.shape[0]):
        slots[slot, WRITTEN] = 0
    n = values.shape[0]
    start, velocity_count, velocity_at = _layout(raw, names_at, names, n)
    no_cold = (cold.NOT_RUN, 0.0, 0.0, 0.0, 0, 0, 0, 0, 0)
    if start < 0:
        return (MISS, 0.0, 0.0, 0.0, 0, 0, 0), 0, 0, 0, 0, 0, 0, no_cold
    stamp_ns, by_node = _stamp(raw, stamping, receipt_ns)
    sec = stamp_ns // 1_000_000_000
    nanosec = stamp_ns - sec * 1_000_000_000
    value_bytes = values.view(np.uint8)
    for k in range(8 * n):
        value_bytes[k] = raw[start + k]
    began = monotonic_ns()
    result = kernel.warm_cycle(legs, vectors, settings, values, order, cols, jac, work)
    code, worst, _, condition, gnrmd, simplified, factorizations = result
    how = outputs.WARM
    after = no_cold
    if code != kernel.CONVERGED and code != kernel.BAD_INPUT and cold_flags[COLD_HERE] != 0:
        after = cold.after_warm(legs, vectors, settings, values, order, net, start_pose, cols,
                                jac, work, settings[kernel.THRESHOLD], settings[kernel.TOLERANCE],
                                np.int64(settings[kernel.BUDGET]), code, gnrmd, simplified,
                                factorizations, cold_flags[WARM_START] != 0)
        if after[0] == kernel.CONVERGED:  # the stats' cold start, as FKResult has it
            code, worst, gnrmd, simplified, factorizations = (after[0], after[1], after[4],
                                                              after[5], after[6])
            condition = vectors[kernel.STATE, kernel.CONDITION]
            jump = 1 if result[0] == kernel.INPUT_JUMP else 2 if \
                result[0] == kernel.BRANCH_JUMP else 0
            how = 1 + after[7] + 2 * jump
    solve_ns = monotonic_ns() - began
    if code != kernel.CONVERGED:
        return (result, stamp_ns, solve_ns, outputs.RATES_NONE, by_node, velocity_count,
                velocity_at, after)
    pose = vectors[kernel.POSE, :6]
    estimates.track_push(track, stamps, pose, stamp_ns)
    rates_state = outputs.RATES_NONE
    if slots[TWIST, WANT] != 0:
        rates_state = _rates(raw, velocity_count, velocity_at, order, per_leg, numbers)
    outputs.put_stamp(buffer, slots[POSE, START] + 4, sec, nanosec)
    outputs.put_pose7(buffer, slots[POSE, outputs.DATA_AT], pose, numbers)
    slots[POSE, WRITTEN] = slots[POSE, SIZE]
    if slots[TF, WANT] != 0:  # after the encapsulation and the transforms' count
        outputs.put_stamp(buffer, slots[TF, START] + 8, sec, nanosec)
        outputs.put_doubles(buffer, slots[TF, outputs.DATA_AT], numbers, 0, 7)
        slots[TF, WRITTEN] = slots[TF, SIZE]
    if slots[COV, WANT] != 0 or slots[TWIST, WANT] != 0:
        outputs.write_estimates(buffer, slots, sec, nanosec, legs, pose, cols, jac, work,
                                vectors[kernel.STATE, kernel.HAVE_COLS] != 0.0, rates_state,
                                per_leg, est, track, stamps, numbers)
    if slots[STATS, WANT] != 0 or slots[MARKERS, WANT] != 0:
        outputs.write_others(buffer, slots, control, sec, nanosec, legs, pose, keys,
                             key_offsets, marker_offsets, numbers, gnrmd, simplified,
                             factorizations, solve_ns, worst, condition,
                             settings[kernel.THRESHOLD], how)
    return result, stamp_ns, solve_ns, rates_state, by_node, velocity_count, velocity_at, after


def _cold_arrays(arrays: Optional[ColdArrays]) -> tuple:
    """Return (net, start_pose, cold_flags) of the compiled call from the solver's arrays."""
    flags = np.zeros(2, dtype=np.int64)
    if arrays is None:  # the guess runs in Python: every cold start goes back to the solver
        return cold.NO_NETWORK, np.zeros(6), flags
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


# CycleRun.kind: the plan's slots hold every output of the message; read, and solved past a
# failed warm cycle; not the armed layout, nothing read (decode it the general way).
KIND_WRITTEN = 'written'
KIND_SOLVED = 'solved'
KIND_MISS = 'miss'


class CycleRun(NamedTuple):
    """
    What :meth:`SerializedCycle.run` did with one message.

    :ivar kind: :data:`KIND_WRITTEN`, :data:`KIND_SOLVED` or :data:`KIND_MISS`.
    :ivar cycle: the :class:`Cycle` (publish its outputs when ``cycle.success``), SOLVED only.
    :ivar stamp_ns: the stamp of its outputs, ns, SOLVED only.
    :ivar velocities: the message's velocities in its order, SOLVED only.
    """

    kind: str
    cycle: Optional[Cycle] = None
    stamp_ns: int = 0
    velocities: Sequence[float] = ()


RUN_WRITTEN = CycleRun(KIND_WRITTEN)
RUN_MISS = CycleRun(KIND_MISS)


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
    """

    def __init__(self, pipeline: FKPipeline, reader: cdr.JointStateReader,
                 plan: OutputPlan, stamping: int = STAMP_HEADER) -> None:
        self.pipeline = pipeline
        self.stamping = stamping
        self.by_node = int(stamping == STAMP_RECEIPT)
        self._reader = reader
        self.plan = plan
        self._names_at = -1
        self._legs = pipeline.legs  # its order_version: read every message
        self._armed_version = -1  # the legs' order_version when armed
        self._names_bytes = b''
        self._names = np.zeros(0, dtype=np.int16)
        n = pipeline.geometry.n_legs
        self.arrays = CycleArrays(
            plan.buffer, plan.slots, plan.control, plan.per_leg, plan.numbers, plan.keys,
            plan.key_offsets, plan.marker_offsets, estimates.estimate_array(n),
            pipeline.estimates.track, pipeline.estimates.track_stamps, *pipeline.kernel_arrays,
            *_cold_arrays(pipeline.cold_arrays))
        self._arrays = tuple(self.arrays)  # * of a plain tuple: CPython's fast path
        self._take = pipeline.take_kernel_result
        # Its own arrays and checked bytes only: the compiled call without type dispatch.
        self._cycle = kernel.entry_point(joint_state_cycle)

    @property
    def armed(self) -> bool:
        """Whether :meth:`run` may take the compiled path."""
        return self._names_at >= 0

    def arm(self) -> None:
        """Arm for the reader's last names if the pipeline matched them, else disarm."""
        pipeline = self.pipeline
        names = self._legs.matched_names
        layout = self._reader.names_layout
        if (names is None or layout is None or layout.names != names
                or not _LITTLE_ENDIAN_HOST
                or len(names) != pipeline.geometry.n_legs):  # other joints: the general way
            self._names_at = -1
            self._armed_version = -1
        elif (self._legs.order_version != self._armed_version
              or layout.raw != self._names_bytes or layout.offset != self._names_at):
            self._armed_version = self._legs.order_version
            self._names_bytes = layout.raw
            self._names = names_pattern(layout.raw, layout.offset)
            self._names_at = layout.offset

    def armed_layout(self) -> Optional[Tuple[int, np.ndarray]]:
        """Return (where the names start, their pattern) while armed and current, else None."""
        if self._names_at < 0 or self._legs.order_version != self._armed_version:
            return None
        return self._names_at, self._names

    def run(self, raw: bytes, receipt_ns: int = -1) -> CycleRun:
        """
        Solve one message if it has the armed layout.

        A converged cycle, warm or cold, is counted in the pipeline's statistics and its
        outputs are in the plan's slots (:data:`RUN_WRITTEN`); one that did not converge,
        or whose cold start the solver takes up in Python, is the pipeline's
        :class:`Cycle` (:data:`KIND_SOLVED`).

        :param receipt_ns: the node's clock at its arrival (ns), for a stamp on arrival under
            /clock; -1: the compiled cycle reads the system's clock, the ROS clock then.
        """
        if self._legs.order_version != self._armed_version:
            return RUN_MISS  # the leg order was made again since arm(): not the armed bytes
        if raw.__class__ is not bytes:  # a bytearray or memoryview: what the call reads
            raw = bytes(raw)
        # CycleAnswer's fields, unpacked: the steady state reads them once each.
        (result, stamp_ns, solve_ns, rates, by_node, velocity_count, velocity_at,
         cold_out) = self._cycle(raw, self.stamping, receipt_ns, self._names_at, self._names,
                                 *self._arrays)
        if result[0] == MISS:
            return RUN_MISS
        self.by_node = by_node
        cycle = self._take(result, stamp_ns, solve_ns * 1e-9, by_node, rates == RATES_BAD,
                           cold_out)
        if cycle is None:
            return RUN_WRITTEN
        velocities = (np.frombuffer(raw, '<f8', velocity_count, velocity_at).tolist()
                      if velocity_count else [])
        return CycleRun(KIND_SOLVED, cycle, stamp_ns, velocities)
