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
The estimator outputs compiled for the warm cycle: a J+ that serves, covariance and twist.

The compiled code is ``_estimates.pyx``; this module is its Python face.

:mod:`.uncertainty` is the numpy reference (an SVD at the exact pose; tests hold these equal
to it). These run inside the node's compiled cycle from what the cycle already has: the
solver's C = J+(P_c) in ``cols`` with J(P_c) in ``jac``, where the last factorization left
them.

Which J+ serves at the solved pose P: a pair (J(P_c), C) with

    rho = ||J(P) - J(P_c)||_1 ||C||_1 <= :data:`ESTIMATE_TOLERANCE`

(1-norms, C as the 6 x n matrix). First the solver's pair, then the estimator's own, else the
estimator's pair is renewed at P (the solver's state is never touched). To first order,
J+(P) = C - C dJ C for six legs, plus a term no larger for n > 6, so the J+ used is within
2 rho of J+(P), relative: the twist from leg rates within 0.2 %, the covariance (two factors
of J+) within 0.4 %. Units as in :mod:`.uncertainty`: m, rad, base-frame axes, ROS order.

Array layouts (besides :mod:`.kernel`'s):

- ``est`` (3n + 1, 6): rows [0, n) the estimator's J, [n, 2n) its C by columns, [2n, 3n)
  J(P) scratch, row 3n :data:`HAVE_OWN` and :data:`RENEWALS`;
- ``track`` (2, 6): the previous and the current solved pose; ``stamps`` int64 (3,): their
  stamps (ns, :data:`NO_STAMP` when unknown), then how many of the two rows hold a pose.
"""

import numpy as np

from . import _estimates

# The largest rho = ||dJ||_1 ||C||_1 at which a C still serves the estimates (see the module).
ESTIMATE_TOLERANCE = 1e-3

# Which C serves (serving_pinv's answer).
SOLVER_C = 0
OWN_C = 1
NO_C = -1  # J(P) singular: no estimate

# Columns of est's last row.
HAVE_OWN = 0
RENEWALS = 1

# A track stamp that is not known (a pose solved without a stamp); the entry of ``stamps``
# that counts the poses held (0 clears the track).
NO_STAMP = np.iinfo(np.int64).min
TRACKED = 2


def estimate_array(n_legs: int) -> np.ndarray:
    """Return a fresh ``est`` array for ``n_legs`` legs (no own C yet)."""
    return np.zeros((3 * n_legs + 1, 6))


def track_arrays() -> tuple:
    """Return a fresh, empty (``track``, ``stamps``)."""
    return np.zeros((2, 6)), np.array([NO_STAMP, NO_STAMP, 0], dtype=np.int64)


# The compiled estimator outputs on arrays (see _estimates.pyx), for Python callers.
staleness = _estimates.py_staleness
serving_pinv = _estimates.py_serving_pinv
covariance = _estimates.py_covariance
twist_from_rates = _estimates.py_twist_from_rates
twist_from_poses = _estimates.py_twist_from_poses
track_push = _estimates.py_track_push
track_interval = _estimates.py_track_interval
