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
The cold start in one compiled call: the network's guess (Section III.A), then the centre.

:func:`network_guess` evaluates the n-h-6 initial-guess network (eq. 6) from its weights
packed in one array (:func:`pack`); :func:`cold_cycle` is :meth:`FKSolver._cold` for a
network given so (or none): each start in turn, within what is left of the cycle's budget,
until one converges inside the workspace; :func:`after_warm` takes a warm cycle's result
(no P_pre, or a failure) to the cold start, reading the inputs when the warm cycle did not.
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

from .kernel import _deviation as deviation  # eq. (21) and the input checks, one pass
from .kernel import (BAD_INPUT, CONVERGED, F, forget, HAVE_COLS, HAVE_POSE, HIGH, in_bounds,
                     iterate, LOW, MEASURED, MODEL, NOT_WARM, OFFSET, OUTSIDE_WORKSPACE, POSE,
                     RENEW_RATIO, residual, RULE, SCRATCH, STATE, VECTOR_ROWS)

# cold_cycle's source of the last start: none tried (the budget was spent), or which.
SOURCE_NONE, SOURCE_NETWORK, SOURCE_CENTRE = -1, 0, 1
# The code of a caller's after_warm result when it ran no cold start (no kernel code).
NOT_RUN = -100
SOURCES = ('network', 'centre')
NO_NETWORK = np.zeros(0)

_A1 = 'float64[::1]'
_A2 = 'float64[:, ::1]'


def pack(in_offset, in_scale, w1, b1, w2, b2, out_scale, out_offset) -> np.ndarray:
    """
    Return a network's weights as :func:`network_guess` takes them: one float64 array.

    y = (sigmoid((x - in_offset) in_scale w1 + b1) w2 + b2) / out_scale + out_offset, with
    w1 of shape (n, h) and w2 (h, 6). w1 is stored by hidden unit (its transpose), so each
    unit's weights are contiguous.
    """
    n, h = np.shape(w1)
    parts = [np.array([n, h], dtype=float), in_offset, in_scale, np.transpose(w1), b1,
             np.ravel(w2), b2, out_scale, out_offset]
    return np.ascontiguousarray(np.concatenate([np.ravel(p) for p in parts]), dtype=float)


@njit(f'boolean({_A1}, {_A1}, {_A1}, {_A1})', cache=True, nogil=True)
def network_guess(net, x, out, scratch):
    """
    Write the network's pose (rad, m) for displacements ``x`` (m) into ``out`` (6); eq. (6).

    ``scratch`` holds the scaled inputs (n). Return whether every output is finite.
    """
    n = int(net[0])
    h = int(net[1])
    a = 2
    s = a + n
    w1 = s + n
    b1 = w1 + n * h
    w2 = b1 + h
    b2 = w2 + h * 6
    t = b2 + 6
    c = t + 6
    for i in range(n):
        scratch[i] = (x[i] - net[a + i]) * net[s + i]
    # Six scalar sums, not out[k]: stores to out would chain every unit to the one before.
    y0, y1, y2 = net[b2], net[b2 + 1], net[b2 + 2]
    y3, y4, y5 = net[b2 + 3], net[b2 + 4], net[b2 + 5]
    for j in range(h):
        v = net[b1 + j]
        row = w1 + j * n
        for i in range(n):
            v += scratch[i] * net[row + i]
        g = 1.0 / (1.0 + math.exp(-v))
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
    finite = True
    for k in range(6):
        out[k] = out[k] / net[t + k] + net[c + k]
        if not abs(out[k]) < math.inf:
            finite = False
    return finite


_COLD = 'Tuple((int64, float64, float64, float64, int64, int64, int64, int64, int64))'


@njit(f'{_COLD}({_A2}, {_A2}, {_A1}, {_A1}, {_A1}, {_A2}, {_A2}, {_A2}, float64, float64, '
      'int64, int64, int64, int64, boolean)', cache=True, nogil=True)
def cold_cycle(legs, vectors, settings, net, start, cols, jac, work, threshold, tolerance,
               max_iterations, gnrmd_iterations, simplified_iterations, factorizations,
               warm_start):
    """
    Solve from a cold start: the network's guess (``net``, empty: none), then ``start``.

    The state is reset first (no P_pre, no C); each start gets what is left of
    ``max_iterations`` after the steps already spent (``gnrmd_iterations``,
    ``simplified_iterations``, counted in with ``factorizations``). A converged pose outside
    the workspace is another assembly mode: the next start is tried. With ``warm_start`` a
    solution becomes P_pre.

    :return: (code, worst, total, condition, gnrmd_iterations, simplified_iterations,
        factorizations in all, the source of the last start tried (SOURCE_*), the budget it
        had).
    """
    n = legs.shape[0]
    pose = vectors[POSE, :6]
    f = vectors[F, :n]
    measured = vectors[MEASURED, :n]
    state = vectors[STATE]
    scratch = vectors[SCRATCH:VECTOR_ROWS]
    forget(vectors)
    code, worst, total, condition = -1, math.inf, math.inf, math.nan
    source, budget = SOURCE_NONE, 0
    guess = scratch[4, :6]  # free in a cold start (the warm cycle's P_pre)
    for attempt in (SOURCE_NETWORK, SOURCE_CENTRE):
        if attempt == SOURCE_NETWORK:
            if net.shape[0] == 0 or not network_guess(net, measured, guess, scratch[3]):
                continue
        else:
            guess[:] = start
        source = attempt
        budget = max_iterations - gnrmd_iterations - simplified_iterations
        if budget <= 0:  # the pose stays the warm cycle's last iterate
            break
        pose[:] = guess
        state[HAVE_COLS] = 0.0
        worst, total = residual(legs, pose, measured, f)
        code, worst, total, condition, g, s, k = iterate(
            legs, pose, measured, f, worst, total, cols, state, threshold, tolerance, budget,
            int(settings[RULE]), settings[RENEW_RATIO], True, jac, work, scratch)
        gnrmd_iterations += g
        simplified_iterations += s
        factorizations += k
        if code == CONVERGED:
            if in_bounds(pose, vectors[LOW, :6], vectors[HIGH, :6]):
                if warm_start:
                    state[HAVE_POSE] = 1.0
                    for i in range(n):
                        vectors[MODEL, i] = measured[i] + f[i]
                break
            code = OUTSIDE_WORKSPACE
    return (code, worst, total, condition, gnrmd_iterations, simplified_iterations,
            factorizations, source, budget)


@njit(f'{_COLD}({_A2}, {_A2}, {_A1}, {_A1}, int64[::1], {_A1}, {_A1}, {_A2}, {_A2}, {_A2}, '
      'float64, float64, int64, int64, int64, int64, int64, boolean)', cache=True, nogil=True)
def after_warm(legs, vectors, settings, values, order, net, start, cols, jac, work, threshold,
               tolerance, max_iterations, warm_code, gnrmd_iterations, simplified_iterations,
               factorizations, warm_start):
    """
    Go on from a warm cycle that did not converge (``warm_code``) to :func:`cold_cycle`.

    Without P_pre (:data:`NOT_WARM`) the warm cycle read nothing: the inputs (as
    :func:`kernel.warm_cycle` takes them) are read and checked here first; code
    :data:`BAD_INPUT` (nothing solved) when they cannot be solved.
    """
    n = legs.shape[0]
    if warm_code == NOT_WARM:
        if values.shape[0] != n:
            return (BAD_INPUT, math.inf, math.inf, math.nan, 0, 0, 0, SOURCE_NONE, 0)
        vectors[MODEL, :n] = 0.0
        ok, _, _ = deviation(legs, values, order, vectors[OFFSET, :n], vectors[MODEL, :n],
                             vectors[MEASURED, :n], vectors[F, :n])
        if not ok:
            return (BAD_INPUT, math.inf, math.inf, math.nan, 0, 0, 0, SOURCE_NONE, 0)
    return cold_cycle(legs, vectors, settings, net, start, cols, jac, work, threshold,
                      tolerance, max_iterations, gnrmd_iterations, simplified_iterations,
                      factorizations, warm_start)
