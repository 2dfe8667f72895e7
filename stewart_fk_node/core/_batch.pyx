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
Many cycles in one compiled call: see :mod:`.batch` (FKSolver.solve_batch).

Each row's solve time is read inside the loop, so it is the method's own cost (what the
paper's Table 3 times), not that of a Python call.
"""

from libc.math cimport INFINITY
from libc.stdint cimport int64_t

from ._clock cimport monotonic_ns
from ._cold_start cimport after_warm, ColdOut, CycleOut, NOT_RUN, solve_cycle
from ._kernel cimport BAD_INPUT, BUDGET, forget, NOT_WARM, POSE, THRESHOLD, TOLERANCE

# Columns of the rows' integer output (batch.py's _CODE ...), and the sources it adds.
cdef enum:
    COL_CODE = 0
    COL_GNRMD = 1
    COL_SIMPLIFIED = 2
    COL_FACTORIZATIONS = 3
    COL_COLD = 4
    COL_SOURCE = 5
    FROM_PREVIOUS = -1
    FROM_NOTHING = -2


def rows(const double[:, ::1] legs, double[:, ::1] vectors, const double[::1] settings,
         const double[:, ::1] values, const int64_t[::1] order, double[:, ::1] cols,
         double[:, ::1] jac, double[:, ::1] work, const double[::1] net,
         const double[::1] start, bint warm_start, double[:, ::1] poses,
         int64_t[:, ::1] counts, double[::1] worst, int64_t[::1] times_ns):
    """Solve each row of ``values`` in turn; write its pose, counts, residual and time (ns)."""
    cdef double residual
    cdef int64_t code, began
    cdef Py_ssize_t r, k
    cdef CycleOut cycle
    with nogil:
        for r in range(values.shape[0]):
            began = monotonic_ns()
            cycle = solve_cycle(legs, vectors, settings, values[r], order, net, start, cols,
                                jac, work, True, warm_start)
            code = cycle.warm.code
            counts[r, COL_COLD] = 0
            counts[r, COL_SOURCE] = FROM_PREVIOUS
            residual = cycle.warm.worst
            counts[r, COL_GNRMD] = cycle.warm.gnrmd_iterations
            counts[r, COL_SIMPLIFIED] = cycle.warm.simplified_iterations
            counts[r, COL_FACTORIZATIONS] = cycle.warm.factorizations
            if cycle.cold.code != NOT_RUN:
                counts[r, COL_COLD] = 1
                if cycle.cold.code >= 0:  # else: no budget was left for a cold start
                    code = cycle.cold.code
                    residual = cycle.cold.worst
                counts[r, COL_GNRMD] = cycle.cold.gnrmd_iterations
                counts[r, COL_SIMPLIFIED] = cycle.cold.simplified_iterations
                counts[r, COL_FACTORIZATIONS] = cycle.cold.factorizations
                if cycle.cold.source >= 0:
                    counts[r, COL_SOURCE] = cycle.cold.source
            if code == BAD_INPUT:
                forget(vectors)
                for k in range(6):
                    poses[r, k] = start[k]
                residual = INFINITY
                counts[r, COL_COLD] = 1
                counts[r, COL_SOURCE] = FROM_NOTHING
            else:
                for k in range(6):
                    poses[r, k] = vectors[POSE, k]
            counts[r, COL_CODE] = code
            worst[r] = residual
            times_ns[r] = monotonic_ns() - began


def three_starts(const double[:, ::1] legs, double[:, ::1] vectors, const double[::1] settings,
                 const double[:, ::1] values, const int64_t[::1] order, double[:, ::1] cols,
                 double[:, ::1] jac, double[:, ::1] work, const double[::1] net,
                 const double[::1] centre, const double[:, ::1] guesses,
                 int64_t[:, :, ::1] out):
    """
    Cold-start each row three ways in turn, no P_pre: the network, ``guesses[r]``, the centre.

    ``out[start, row]``: time (ns), kernel code, steps, factorizations (the bench's floor of
    Table 3's ratio: a network that cost nothing).
    """
    cdef double threshold = settings[THRESHOLD]
    cdef double tolerance = settings[TOLERANCE]
    cdef int64_t budget = <int64_t>settings[BUDGET], began
    cdef Py_ssize_t r
    cdef int which
    cdef ColdOut got
    cdef const double[::1] no_network = net[:0]
    cdef const double[::1] network
    cdef const double[::1] start
    with nogil:
        for r in range(values.shape[0]):
            for which in range(3):
                # statements, not conditional expressions, for memoryviews (see design.md)
                if which == 0:
                    network = net
                else:
                    network = no_network
                if which == 1:
                    start = guesses[r]
                else:
                    start = centre
                began = monotonic_ns()
                got = after_warm(legs, vectors, settings, values[r], order, network, start,
                                 cols, jac, work, threshold, tolerance, budget, NOT_WARM, 0, 0,
                                 0, False)
                out[which, r, 0] = monotonic_ns() - began
                out[which, r, 1] = got.code
                out[which, r, 2] = got.gnrmd_iterations + got.simplified_iterations
                out[which, r, 3] = got.factorizations
