# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
# cython: cdivision=True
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
The node's steady state, compiled: serialized JointState in, every output out, in one call.

See :mod:`.fast_path` (when the call is taken, what goes the general way) and
:mod:`.replay_batch` (many messages in one call). :class:`CompiledCycle` holds one node's arrays
(:class:`fast_path.CycleArrays`), checked once when it is made, so that a message costs
one call with its bytes.
"""

from libc.math cimport fabs, INFINITY
from libc.stdint cimport int16_t, int32_t, int64_t, uint32_t
from libc.string cimport memcpy

from ._outputs cimport (DATA_AT, put_doubles, put_pose7, put_stamp, RATES_BAD, RATES_NONE,
                        RATES_VALID, SIZE, SLOT_COV, SLOT_MARKERS, SLOT_POSE, SLOT_STATS,
                        SLOT_TF, SLOT_TWIST, START, WANT, WARM, write_estimates, write_others,
                        WRITTEN)
from ..core._clock cimport monotonic_ns, realtime_ns
from ..core._cold_start cimport cold_tuple, ColdOut, CycleOut, NOT_RUN, not_run, solve_cycle
from ..core._estimates cimport track_push
from ..core._kernel cimport (BRANCH_JUMP, CONDITION, CONVERGED, HAVE_COLS, INPUT_JUMP,
                             KernelOut, out_tuple, POSE, STATE, THRESHOLD)

cdef enum:
    MISS = -1
    COLD_HERE = 0
    WARM_START = 1
    STAMP_HEADER = 0
    STAMP_RECEIPT = 1
    STAMP_AUTO = 2


def constants():
    """Return the codes as this module compiles them (fast_path's and stamps' names)."""
    return dict(MISS=MISS, COLD_HERE=COLD_HERE, WARM_START=WARM_START,
                STAMP_HEADER=STAMP_HEADER, STAMP_RECEIPT=STAMP_RECEIPT, STAMP_AUTO=STAMP_AUTO)


cdef struct Layout:
    int64_t start            # where the n positions start; -1: not the armed layout
    int64_t velocity_count   # the velocities in the message
    int64_t velocity_at      # where they start


cdef struct Answer:
    # what one message gave (fast_path.CycleAnswer names the same fields)
    KernelOut result
    int64_t stamp_ns
    int64_t solve_ns
    int64_t rates
    int64_t by_node
    int64_t velocity_count
    int64_t velocity_at
    ColdOut cold_out


cdef inline uint32_t u32(const unsigned char* raw, int64_t offset) noexcept nogil:
    return (<uint32_t>raw[offset] | (<uint32_t>raw[offset + 1] << 8)
            | (<uint32_t>raw[offset + 2] << 16) | (<uint32_t>raw[offset + 3] << 24))


cdef inline int64_t pad(int64_t offset, int64_t align) noexcept nogil:
    """The padding before ``offset`` to ``align`` (CDR aligns from byte 4)."""
    cdef int64_t rest = (offset - 4) % align
    if rest < 0:
        rest += align
    return (align - rest) % align


cdef Layout layout(const unsigned char* raw, int64_t size, int64_t names_at,
                   const int16_t[::1] names, int64_t n) noexcept nogil:
    """
    Find the positions (and the velocities) of a message with the armed layout.

    Little-endian CDR with the bytes ``names`` at ``names_at`` (-1: a padding byte, any
    value), exactly n positions, and velocity and effort sequences that end inside the
    message; else ``start`` is -1.
    """
    cdef Layout found
    cdef int64_t offset, n_bytes = names.shape[0], k, count, sequence
    found.start = -1
    found.velocity_count = 0
    found.velocity_at = 0
    if size < 17 or raw[0] != 0 or raw[1] != 1 or names_at < 0:
        return found
    offset = 16 + <int64_t>u32(raw, 12)  # after the frame_id
    offset += pad(offset, 4)
    if offset != names_at or offset + n_bytes > size:
        return found
    for k in range(n_bytes):
        if raw[offset + k] != names[k] and names[k] >= 0:
            return found
    offset += n_bytes
    offset += pad(offset, 4)  # positions: count, then 8-aligned doubles
    if offset + 4 > size or <int64_t>u32(raw, offset) != n:
        return found
    cdef int64_t start = offset + 4
    start += pad(start, 8)
    offset = start + 8 * n
    cdef int64_t velocity_count = 0, velocity_at = 0
    for sequence in range(2):  # velocity, effort: their ends must lie inside the message
        if offset + 4 > size:
            return found
        count = <int64_t>u32(raw, offset)
        offset += 4
        if count:
            offset += pad(offset, 8)
            if sequence == 0:
                velocity_count = count
                velocity_at = offset
            offset += 8 * count
            if offset > size:
                return found
    found.start = start
    found.velocity_count = velocity_count
    found.velocity_at = velocity_at
    return found


cdef int64_t read_rates(const unsigned char* raw, int64_t count, int64_t at,
                        const int64_t[::1] order, double[:, ::1] per_leg,
                        double[::1] numbers) noexcept nogil:
    """Read the velocities into ``per_leg[0]`` in leg order; return a RATES_* code."""
    cdef Py_ssize_t n = order.shape[0], i
    cdef double rate
    if count == 0:
        return RATES_NONE
    if count != n:
        return RATES_BAD
    memcpy(&numbers[0], raw + at, 8 * n)
    for i in range(n):
        rate = numbers[order[i]]
        if not fabs(rate) < INFINITY:
            return RATES_BAD
        per_leg[0, i] = rate
    return RATES_VALID


cdef inline int64_t stamp_of(const unsigned char* raw, int64_t stamping, int64_t receipt_ns,
                             int64_t* by_node) noexcept nogil:
    """
    Return the outputs' stamp in ns (``input.stamp``); ``by_node``: 1 if the receipt time.

    The receipt time is ``receipt_ns`` when given (>= 0: the ROS clock under /clock), else
    CLOCK_REALTIME, the ROS clock without /clock.
    """
    cdef bint node_time
    cdef int k
    if stamping == STAMP_AUTO:
        node_time = True
        for k in range(4, 12):
            if raw[k] != 0:
                node_time = False
                break
    else:
        node_time = stamping == STAMP_RECEIPT
    if node_time:
        by_node[0] = 1
        return receipt_ns if receipt_ns >= 0 else realtime_ns()
    by_node[0] = 0
    return <int64_t>(<int32_t>u32(raw, 4)) * 1000000000 + <int64_t>u32(raw, 8)


cdef class CompiledCycle:
    """
    One node's arrays for the compiled cycle (a :class:`fast_path.CycleArrays`).

    :ivar names_at: where the armed names start in a message (-1: not armed).
    :ivar names: their pattern (int16, -1 where CDR pads).
    :ivar stamping: the outputs' stamp, a stamps.STAMP_ code.
    """

    cdef readonly object arrays
    cdef public int64_t names_at
    cdef public int64_t stamping
    cdef int16_t[::1] names_view
    cdef object names_array
    cdef unsigned char[::1] buffer
    cdef int64_t[:, ::1] slots
    cdef int64_t[::1] control
    cdef double[:, ::1] per_leg
    cdef double[::1] numbers
    cdef const unsigned char[::1] keys
    cdef const int64_t[::1] key_offsets
    cdef const int64_t[::1] marker_offsets
    cdef double[:, ::1] est
    cdef double[:, ::1] track
    cdef int64_t[::1] stamps
    cdef double[:, ::1] legs
    cdef double[:, ::1] vectors
    cdef double[::1] settings
    cdef double[::1] values
    cdef int64_t[::1] order
    cdef double[:, ::1] cols
    cdef double[:, ::1] jac
    cdef double[:, ::1] work
    cdef const double[::1] net
    cdef const double[::1] start_pose
    cdef int64_t[::1] cold_flags

    def __init__(self, arrays, int64_t stamping=STAMP_HEADER):
        self.arrays = arrays
        self.stamping = stamping
        self.names_at = -1
        (self.buffer, self.slots, self.control, self.per_leg, self.numbers, self.keys,
         self.key_offsets, self.marker_offsets, self.est, self.track, self.stamps, self.legs,
         self.vectors, self.settings, self.values, self.order, self.cols, self.jac, self.work,
         self.net, self.start_pose, self.cold_flags) = arrays

    @property
    def names(self):
        """The armed names' pattern (int16 array)."""
        return self.names_array

    @names.setter
    def names(self, pattern):
        self.names_view = pattern
        self.names_array = pattern

    cdef Answer cycle(self, const unsigned char* raw, int64_t size,
                      int64_t receipt_ns) noexcept nogil:
        """
        Decode, solve warm and write every wanted output of one serialized JointState.

        The message must have the armed layout (else the result's code is MISS: nothing read
        or changed). Then the positions go into ``values`` (the solver's input buffer) and
        the warm cycle runs on the solver's arrays; when it does not converge and
        ``cold_flags[COLD_HERE]``, the cold start follows in the same call. When either
        converges, the pose goes on the ``track`` and into the pose slot, and the other
        wanted slots are written.
        """
        cdef Answer answer
        cdef Py_ssize_t slot, n = self.values.shape[0]
        cdef int64_t sec, nanosec, began, how = WARM, code, jump, gnrmd, simplified
        cdef int64_t factorizations
        cdef double worst, condition
        cdef Layout found
        cdef CycleOut cycle
        for slot in range(self.slots.shape[0]):
            self.slots[slot, WRITTEN] = 0
        answer.cold_out = not_run()
        answer.stamp_ns = 0
        answer.solve_ns = 0
        answer.rates = RATES_NONE
        answer.by_node = 0
        answer.velocity_count = 0
        answer.velocity_at = 0
        found = layout(raw, size, self.names_at, self.names_view, n)
        if found.start < 0:
            answer.result.code = MISS
            answer.result.worst = 0.0
            answer.result.total = 0.0
            answer.result.condition = 0.0
            answer.result.gnrmd_iterations = 0
            answer.result.simplified_iterations = 0
            answer.result.factorizations = 0
            return answer
        answer.velocity_count = found.velocity_count
        answer.velocity_at = found.velocity_at
        answer.stamp_ns = stamp_of(raw, self.stamping, receipt_ns, &answer.by_node)
        sec = answer.stamp_ns // 1000000000
        nanosec = answer.stamp_ns - sec * 1000000000
        if nanosec < 0:  # floor division, as Python's
            sec -= 1
            nanosec += 1000000000
        memcpy(&self.values[0], raw + found.start, 8 * n)
        began = monotonic_ns()
        cycle = solve_cycle(self.legs, self.vectors, self.settings, self.values, self.order,
                            self.net, self.start_pose, self.cols, self.jac, self.work,
                            self.cold_flags[COLD_HERE] != 0, self.cold_flags[WARM_START] != 0)
        answer.result = cycle.warm
        answer.cold_out = cycle.cold
        code = answer.result.code
        worst = answer.result.worst
        condition = answer.result.condition
        gnrmd = answer.result.gnrmd_iterations
        simplified = answer.result.simplified_iterations
        factorizations = answer.result.factorizations
        if answer.cold_out.code == CONVERGED:  # the stats' cold start, as FKResult has it
            code = CONVERGED
            worst = answer.cold_out.worst
            gnrmd = answer.cold_out.gnrmd_iterations
            simplified = answer.cold_out.simplified_iterations
            factorizations = answer.cold_out.factorizations
            condition = self.vectors[STATE, CONDITION]
            jump = (1 if answer.result.code == INPUT_JUMP else
                    2 if answer.result.code == BRANCH_JUMP else 0)
            how = 1 + answer.cold_out.source + 2 * jump
        answer.solve_ns = monotonic_ns() - began
        if code != CONVERGED:
            return answer
        self.write(raw, &answer, sec, nanosec, gnrmd, simplified, factorizations, worst,
                   condition, how)
        return answer

    cdef void write(self, const unsigned char* raw, Answer* answer, int64_t sec,
                    int64_t nanosec, int64_t gnrmd, int64_t simplified, int64_t factorizations,
                    double worst, double condition, int64_t how) noexcept nogil:
        """Track the converged pose and write every wanted output's slot."""
        cdef double[::1] pose = self.vectors[POSE, :6]
        cdef unsigned char* buffer = &self.buffer[0]
        track_push(self.track, self.stamps, pose, answer.stamp_ns)
        if self.slots[SLOT_TWIST, WANT] != 0:
            answer.rates = read_rates(raw, answer.velocity_count, answer.velocity_at,
                                      self.order, self.per_leg, self.numbers)
        put_stamp(buffer, self.slots[SLOT_POSE, START] + 4, sec, nanosec)
        put_pose7(buffer, self.slots[SLOT_POSE, DATA_AT], pose, self.numbers)
        self.slots[SLOT_POSE, WRITTEN] = self.slots[SLOT_POSE, SIZE]
        if self.slots[SLOT_TF, WANT] != 0:  # after the encapsulation and the transforms' count
            put_stamp(buffer, self.slots[SLOT_TF, START] + 8, sec, nanosec)
            put_doubles(buffer, self.slots[SLOT_TF, DATA_AT], self.numbers, 0, 7)
            self.slots[SLOT_TF, WRITTEN] = self.slots[SLOT_TF, SIZE]
        if self.slots[SLOT_COV, WANT] != 0 or self.slots[SLOT_TWIST, WANT] != 0:
            write_estimates(buffer, self.slots, sec, nanosec, self.legs, pose, self.cols,
                            self.jac, self.work, self.vectors[STATE, HAVE_COLS] != 0.0,
                            answer.rates, self.per_leg, self.est, self.track, self.stamps,
                            self.numbers)
        if self.slots[SLOT_STATS, WANT] != 0 or self.slots[SLOT_MARKERS, WANT] != 0:
            write_others(buffer, self.slots, self.control, sec, nanosec, self.legs, pose,
                         self.keys, self.key_offsets, self.marker_offsets, self.numbers, gnrmd,
                         simplified, factorizations, answer.solve_ns, worst, condition,
                         self.settings[THRESHOLD], how)

    def run(self, bytes raw, int64_t receipt_ns=-1):
        """
        Run one message (see :meth:`cycle`); return a :class:`fast_path.CycleAnswer` tuple.

        :param receipt_ns: its arrival on the node's clock (ns), or -1: the system's clock.
        """
        cdef Answer answer = self.cycle(raw, len(raw), receipt_ns)
        # No cold start ran in the steady state: None, not a tuple of a result never made.
        return (out_tuple(answer.result), answer.stamp_ns, answer.solve_ns, answer.rates,
                answer.by_node, answer.velocity_count, answer.velocity_at,
                None if answer.cold_out.code == NOT_RUN else cold_tuple(answer.cold_out))

    def run_batch(self, bytes data, const int64_t[:, ::1] bounds, const int64_t[::1] receipts,
                  unsigned char[::1] out, int64_t[:, ::1] placed, int64_t[:, ::1] sizes,
                  int64_t[:, ::1] ints, double[:, ::1] floats):
        """
        Run message k = ``data[bounds[k, 0]:bounds[k, 1]]`` in turn (see :mod:`.replay_batch`).

        ``receipts[k]`` is its receipt time (ns, or -1). Its answer goes into ``ints[k]`` and
        ``floats[k]`` (batch's columns); the bytes of each slot it wrote are copied into
        ``out`` at ``placed[k, slot]``, ``sizes[k, slot]`` of them (0: not written). Stops
        before a message that is not the armed layout and after one that is not a converged
        warm cycle. Return how many messages were run.
        """
        return self.batch(data, len(data), bounds, receipts, out, placed, sizes, ints, floats)

    cdef Py_ssize_t batch(self, const unsigned char* raw, Py_ssize_t length,
                          const int64_t[:, ::1] bounds, const int64_t[::1] receipts,
                          unsigned char[::1] out, int64_t[:, ::1] placed,
                          int64_t[:, ::1] sizes, int64_t[:, ::1] ints,
                          double[:, ::1] floats) noexcept nogil:
        cdef Py_ssize_t k, slot, count = bounds.shape[0], end = 0, size, first
        cdef Answer answer
        for k in range(count):
            if bounds[k, 0] < 0 or bounds[k, 1] > length or bounds[k, 0] > bounds[k, 1]:
                return k  # not a message of ``data``: the caller's bounds are wrong
            answer = self.cycle(raw + bounds[k, 0], bounds[k, 1] - bounds[k, 0], receipts[k])
            if answer.result.code == MISS:
                return k
            keep(ints[k], floats[k], &answer)
            for slot in range(self.slots.shape[0]):
                size = self.slots[slot, WRITTEN]
                sizes[k, slot] = size
                placed[k, slot] = end
                first = self.slots[slot, START]
                memcpy(&out[0] + end, &self.buffer[0] + first, size)
                end += size
            if answer.result.code != CONVERGED:
                return k + 1
        return count

cdef void keep(int64_t[::1] row, double[::1] values, const Answer* answer) noexcept nogil:
    """Write one message's answer into its rows of the batch's ``ints`` and ``floats``."""
    row[0] = answer.result.code
    row[1] = answer.result.gnrmd_iterations
    row[2] = answer.result.simplified_iterations
    row[3] = answer.result.factorizations
    row[4] = answer.stamp_ns
    row[5] = answer.solve_ns
    row[6] = answer.rates
    row[7] = answer.by_node
    row[8] = answer.velocity_count
    row[9] = answer.velocity_at
    row[10] = answer.cold_out.code
    row[11] = answer.cold_out.gnrmd_iterations
    row[12] = answer.cold_out.simplified_iterations
    row[13] = answer.cold_out.factorizations
    row[14] = answer.cold_out.source
    row[15] = answer.cold_out.budget
    values[0] = answer.result.worst
    values[1] = answer.result.total
    values[2] = answer.result.condition
    values[3] = answer.cold_out.worst
    values[4] = answer.cold_out.total
    values[5] = answer.cold_out.condition
