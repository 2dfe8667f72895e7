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


"""What one input came to (:class:`Cycle`), and the names its failures are counted under."""

from __future__ import annotations

from typing import NamedTuple, Optional

from ..core import FKResult, Status

# Reasons a message is rejected before solving, as counted in the diagnostics.
REJECT_REASONS = ('malformed', 'wrong_count', 'missing_names', 'unknown_names',
                  'duplicate_names', 'non_finite', 'unreachable')
# The solver's failures, as counted in the diagnostics.
FAILURE_STATUSES = tuple(s.value for s in Status
                         if s not in (Status.CONVERGED, Status.INVALID_INPUT))


class Cycle(NamedTuple):
    """
    The outcome of one input message.

    :ivar result: the solver's result, or None when the message was rejected before solving.
    :ivar reject: a REJECT_REASONS entry, '' when solved.
    :ivar message: why it was rejected or failed ('' on success).
    :ivar solve_time_s: time spent in the solver (s).
    """

    result: Optional[FKResult]
    reject: str
    message: str
    solve_time_s: float

    @property
    def success(self) -> bool:
        """Whether a pose may be published."""
        return self.result is not None and self.result.status is Status.CONVERGED
