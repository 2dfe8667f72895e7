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
The method table: each solver method is a step rule of the one loop and its settings' defaults.

The defaults are those of the node's ``solver.*`` parameters (:mod:`stewart_fk_node.params`
takes them from here).
"""

from __future__ import annotations

import enum

from .engine import StepRule

# Renew the carried C when a simplified step shrinks ||F||_2 by less than this factor: the
# paper's monitor (18) alone (factor 1) lets C go stale until steps barely contract. In the
# compiled kernel a factorization costs about ten steps, and a C this fresh saves a step in
# many cycles at 1e-8 m (eq. 23: 2.0 -> 1.66 steps for 0.03 factorizations per cycle).
RENEW_RATIO = 0.01

# Defaults of the run-time settings (the node's solver.* parameters take them from here).
THRESHOLD_M = 1e-4    # epsilon_max, eq. (15)
TOLERANCE_M = 1e-8    # epsilon_min, eq. (19): the paper's 1e-6 cm
MAX_ITERATIONS = 10   # N, eq. (20)

# Defaults of the jump tests (our addition; 0 turns either off): an input change above
# JUMP_THRESHOLD_M in one cycle (5 m/s at 500 Hz) is solved cold from the network's guess; a
# warm solution that moved more than BRANCH_GUARD_RATIO x |J+ dL| is solved again cold.
JUMP_THRESHOLD_M = 0.01
BRANCH_GUARD_RATIO = 5.0


class Method(str, enum.Enum):
    """Solver methods; all share :meth:`Engine.iterate`."""

    DEVIATION_DRIVEN = 'deviation_driven'  # Section III: GNRMD, then simplified Newton
    NEWTON = 'newton'                      # eq. (10) from the start pose
    GNRMD = 'gnrmd'                        # eq. (11)-(15) to the tolerance
    THIRD_ORDER = 'third_order'            # two-step Newton, one Jacobian per iteration


RULES = {
    Method.DEVIATION_DRIVEN: StepRule.DAMPED,
    Method.NEWTON: StepRule.NEWTON,
    Method.GNRMD: StepRule.DAMPED,
    Method.THIRD_ORDER: StepRule.TWO_STEP,
}
