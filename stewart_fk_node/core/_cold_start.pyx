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
The cold start, compiled: the network's guess (Section III.A), then the centre.

See :mod:`.cold_start` (the Python face: the packing of the weights, the source names).
"""

from libc.math cimport exp, fabs, INFINITY, NAN
from libc.stdint cimport int64_t

from ._kernel cimport (BAD_INPUT, BUDGET, CONVERGED, deviation, F, forget, HAVE_COLS, HAVE_POSE,
                       HIGH, in_bounds, iterate, KernelOut, LOW, MEASURED, MODEL, NOT_WARM,
                       OFFSET, OUTSIDE_WORKSPACE, POSE, RENEW_RATIO, residual, RULE, SCRATCH,
                       STATE, THRESHOLD, TOLERANCE, warm_cycle)


def constants():
    """Return the sources and codes as this module compiles them (cold_start's names)."""
    return dict(SOURCE_NONE=SOURCE_NONE, SOURCE_NETWORK=SOURCE_NETWORK,
                SOURCE_CENTRE=SOURCE_CENTRE, NOT_RUN=NOT_RUN)


cdef tuple cold_tuple(ColdOut out):
    return (out.code, out.worst, out.total, out.condition, out.gnrmd_iterations,
            out.simplified_iterations, out.factorizations, out.source, out.budget)


cdef inline ColdOut cold_out(int64_t code, double worst, double total, double condition,
                             int64_t gnrmd, int64_t simplified, int64_t factorizations,
                             int64_t source, int64_t budget) noexcept nogil:
    cdef ColdOut out
    out.code = code
    out.worst = worst
    out.total = total
    out.condition = condition
    out.gnrmd_iterations = gnrmd
    out.simplified_iterations = simplified
    out.factorizations = factorizations
    out.source = source
    out.budget = budget
    return out


cdef ColdOut not_run() noexcept nogil:
    """The result of a caller that ran no cold start (code NOT_RUN)."""
    return cold_out(NOT_RUN, 0.0, 0.0, 0.0, 0, 0, 0, 0, 0)


cdef bint network_guess(const double[::1] net, const double[::1] x, double[::1] out,
                        double[::1] scratch) noexcept nogil:
    """
    Write the network's pose (rad, m) for displacements ``x`` (m) into ``out`` (6); eq. (6).

    ``net``: the weights as cold_start.pack packs them; ``scratch`` holds the scaled inputs (n).
    Return whether every output is finite.
    """
    cdef Py_ssize_t n = <Py_ssize_t>net[0], h = <Py_ssize_t>net[1]
    cdef Py_ssize_t a = 2, s = a + n, w1 = s + n, b1 = w1 + n * h, w2 = b1 + h
    cdef Py_ssize_t b2 = w2 + h * 6, t = b2 + 6, c = t + 6, i, j, k, row, r
    cdef double v, g
    cdef bint finite = True
    for i in range(n):
        scratch[i] = (x[i] - net[a + i]) * net[s + i]
    # Six scalar sums, not out[k]: stores to out would chain every unit to the one before.
    cdef double y0 = net[b2], y1 = net[b2 + 1], y2 = net[b2 + 2]
    cdef double y3 = net[b2 + 3], y4 = net[b2 + 4], y5 = net[b2 + 5]
    for j in range(h):
        v = net[b1 + j]
        row = w1 + j * n
        for i in range(n):
            v += scratch[i] * net[row + i]
        g = 1.0 / (1.0 + exp(-v))
        r = w2 + j * 6
        y0 += g * net[r]
        y1 += g * net[r + 1]
        y2 += g * net[r + 2]
        y3 += g * net[r + 3]
        y4 += g * net[r + 4]
        y5 += g * net[r + 5]
    out[0] = y0
    out[1] = y1
    out[2] = y2
    out[3] = y3
    out[4] = y4
    out[5] = y5
    for k in range(6):
        out[k] = out[k] / net[t + k] + net[c + k]
        if not fabs(out[k]) < INFINITY:
            finite = False
    return finite


cdef ColdOut cold_cycle(const double[:, ::1] legs, double[:, ::1] vectors,
                        const double[::1] settings, const double[::1] net,
                        const double[::1] given, const double[::1] start,
                        double[:, ::1] cols, double[:, ::1] jac,
                        double[:, ::1] work, double threshold, double tolerance,
                        int64_t max_iterations, int64_t gnrmd_iterations,
                        int64_t simplified_iterations, int64_t factorizations,
                        bint warm_start) noexcept nogil:
    """
    Solve from a cold start: the network's guess, then ``start``.

    The guess is ``given`` (6 values a guess called from Python made; empty: none) or else
    the compiled network's (``net``, empty: none).

    The state is reset first (no P_pre, no C); each start gets what is left of
    ``max_iterations`` after the steps already spent (``gnrmd_iterations``,
    ``simplified_iterations``, counted in with ``factorizations``). A converged pose outside
    the workspace is another assembly mode: the next start is tried. With ``warm_start`` a
    solution becomes P_pre.
    """
    cdef Py_ssize_t n = legs.shape[0], w = vectors.shape[1], i, k
    cdef int64_t code = -1, source = SOURCE_NONE, budget = 0, attempt
    cdef double worst = INFINITY, total = INFINITY, condition = NAN
    cdef const double* leg = &legs[0, 0]
    cdef double* v = &vectors[0, 0]
    cdef double* pose = v + POSE * w
    cdef double* f = v + F * w
    cdef double* measured = v + MEASURED * w
    cdef double* state = v + STATE * w
    cdef double* guess = v + (SCRATCH + 4) * w  # free in a cold start (P_pre's row)
    cdef KernelOut out
    forget(vectors)
    for attempt in range(SOURCE_NETWORK, SOURCE_CENTRE + 1):
        if attempt == SOURCE_NETWORK:
            if given.shape[0] == 6:  # tried as it is, as any guess
                for k in range(6):
                    guess[k] = given[k]
            elif net.shape[0] == 0 or not network_guess(net, vectors[MEASURED, :n],
                                                        vectors[SCRATCH + 4, :6],
                                                        vectors[SCRATCH + 3]):
                continue
        else:
            for k in range(6):
                guess[k] = start[k]
        source = attempt
        budget = max_iterations - gnrmd_iterations - simplified_iterations
        if budget <= 0:  # the pose stays the warm cycle's last iterate
            break
        for k in range(6):
            pose[k] = guess[k]
        state[HAVE_COLS] = 0.0
        worst = residual(leg, n, pose, measured, f, &total)
        out = iterate(leg, n, pose, measured, f, worst, total, &cols[0, 0], state, threshold,
                      tolerance, budget, <int64_t>settings[RULE], settings[RENEW_RATIO], True,
                      &jac[0, 0], &work[0, 0], v + SCRATCH * w, w)
        code = out.code
        worst = out.worst
        total = out.total
        condition = out.condition
        gnrmd_iterations += out.gnrmd_iterations
        simplified_iterations += out.simplified_iterations
        factorizations += out.factorizations
        if code == CONVERGED:
            if in_bounds(pose, v + LOW * w, v + HIGH * w):
                if warm_start:
                    state[HAVE_POSE] = 1.0
                    for i in range(n):
                        v[MODEL * w + i] = measured[i] + f[i]
                break
            code = OUTSIDE_WORKSPACE
    return cold_out(code, worst, total, condition, gnrmd_iterations, simplified_iterations,
                    factorizations, source, budget)


cdef ColdOut after_warm(const double[:, ::1] legs, double[:, ::1] vectors,
                        const double[::1] settings, const double[::1] values,
                        const int64_t[::1] order, const double[::1] net,
                        const double[::1] start, double[:, ::1] cols, double[:, ::1] jac,
                        double[:, ::1] work, double threshold, double tolerance,
                        int64_t max_iterations, int64_t warm_code, int64_t gnrmd_iterations,
                        int64_t simplified_iterations, int64_t factorizations,
                        bint warm_start) noexcept nogil:
    """
    Go on from a warm cycle that did not converge (``warm_code``) to :func:`cold_cycle`.

    Without P_pre (NOT_WARM) the warm cycle read nothing: the inputs (as the warm cycle takes
    them) are read and checked here first; code BAD_INPUT (nothing solved) when they cannot
    be solved.
    """
    cdef Py_ssize_t n = legs.shape[0], w = vectors.shape[1], i
    cdef double worst, total
    cdef double* v = &vectors[0, 0]
    if warm_code == NOT_WARM:
        if values.shape[0] != n:
            return cold_out(BAD_INPUT, INFINITY, INFINITY, NAN, 0, 0, 0, SOURCE_NONE, 0)
        for i in range(n):
            v[MODEL * w + i] = 0.0
        if not deviation(&legs[0, 0], n, &values[0], &order[0], v + OFFSET * w, v + MODEL * w,
                         v + MEASURED * w, v + F * w, &worst, &total):
            return cold_out(BAD_INPUT, INFINITY, INFINITY, NAN, 0, 0, 0, SOURCE_NONE, 0)
    return cold_cycle(legs, vectors, settings, net, net[:0], start, cols, jac, work,
                      threshold, tolerance, max_iterations, gnrmd_iterations,
                      simplified_iterations, factorizations, warm_start)


cdef CycleOut solve_cycle(const double[:, ::1] legs, double[:, ::1] vectors,
                          const double[::1] settings, const double[::1] values,
                          const int64_t[::1] order, const double[::1] net,
                          const double[::1] start, double[:, ::1] cols, double[:, ::1] jac,
                          double[:, ::1] work, bint cold_here, bint warm_start) noexcept nogil:
    """
    One cycle as every compiled caller runs it: the warm cycle, then the cold start.

    The cold start follows a warm cycle that did not converge (not bad input), within what
    is left of the budget, when ``cold_here`` (the network is compiled, or there is none);
    else the caller's solver takes the cycle up. The thresholds and the budget are the
    settings'.
    """
    cdef CycleOut out
    out.warm = warm_cycle(legs, vectors, settings, values, order, cols, jac, work)
    out.cold = not_run()
    if out.warm.code != CONVERGED and out.warm.code != BAD_INPUT and cold_here:
        out.cold = after_warm(legs, vectors, settings, values, order, net, start, cols, jac,
                              work, settings[THRESHOLD], settings[TOLERANCE],
                              <int64_t>settings[BUDGET], out.warm.code,
                              out.warm.gnrmd_iterations, out.warm.simplified_iterations,
                              out.warm.factorizations, warm_start)
    return out


def py_network_guess(const double[::1] net, const double[::1] x, double[::1] out,
                     double[::1] scratch):
    """The network's pose for displacements ``x`` into ``out``; whether it is finite."""
    return network_guess(net, x, out, scratch)
