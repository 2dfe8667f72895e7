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

The compiled code is ``_cold.pyx``; this module is its Python face.

:func:`network_guess` evaluates the n-h-6 initial-guess network (eq. 6) from its weights
packed in one array (:func:`pack`). ``_cold.cold_cycle`` is every solver's cold start: each
start in turn (a guess given from Python, or the compiled network's; then the centre),
within what is left of the cycle's budget, until one converges inside the workspace;
``_cold.after_warm`` takes a warm cycle's result (no P_pre, or a failure) to it, reading the
inputs when the warm cycle did not, and ``_cold.solve_cycle`` is the whole cycle.
"""

from __future__ import annotations

import numpy as np

from . import _cold

# cold_cycle's source of the last start: none tried (the budget was spent), or which.
SOURCE_NONE, SOURCE_NETWORK, SOURCE_CENTRE = -1, 0, 1
# The code of a caller's after_warm result when it ran no cold start (no kernel code).
NOT_RUN = -100
SOURCES = ('network', 'centre')
NO_NETWORK = np.zeros(0)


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


# The compiled network's guess on arrays (see _cold.pyx), for Python callers (the guess
# called from Python, the bench). The cold start itself is _cold.cold_cycle / after_warm.
network_guess = _cold.py_network_guess
