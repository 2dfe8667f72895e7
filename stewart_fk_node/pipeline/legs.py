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


"""Which value of a JointState is which leg: the names matched to ``joint_names``."""

from __future__ import annotations

from typing import List, Optional, Sequence, Tuple

import numpy as np


class LegMatcher:
    """
    Match a message's names to the legs, once per change of names.

    Drivers send the same names every time: the match is cached, and :attr:`order_version`
    counts the times it was made or dropped, so that a caller that cached the layout of those
    names (the compiled cycle) tells by it that they no longer hold.

    :param joint_names: leg i's joint name, in the geometry's leg order.
    :param ignore_unknown_joints: other joints in the message are skipped, not refused.
    :ivar matched_names: the names the leg order was made from (None after a mismatch).
    :ivar order: the message index of each leg, for :attr:`matched_names`.
    :ivar gather: the same as an array when other joints come too (their values are taken
        out first), else None (the solver reads the message's order itself).
    """

    def __init__(self, joint_names: Sequence[str], ignore_unknown_joints: bool) -> None:
        self.joint_names = list(joint_names)
        self._index = {name: i for i, name in enumerate(self.joint_names)}
        self.ignore_unknown_joints = bool(ignore_unknown_joints)
        self.matched_names: Optional[List[str]] = None
        self.order: Optional[List[int]] = None
        self.gather: Optional[np.ndarray] = None
        self.order_version = 0

    def match(self, names: Sequence[str]) -> Tuple[str, str]:
        """
        Make the leg order for ``names`` unless they are the names matched last.

        :return: ('', '') when matched, else (a REJECT_REASONS entry, why).
        """
        if names == self.matched_names:
            return '', ''
        self.order_version += 1
        order, reason, message = self._order_of(list(names))
        if order is None:
            self.matched_names = None
            return reason, message
        self.matched_names = list(names)
        self.order = order
        self.gather = np.array(order) if len(names) != len(order) else None
        return '', ''

    def _order_of(self, names: List[str]) -> Tuple[Optional[List[int]], str, str]:
        """Return the message index of each leg, or a reject reason and message."""
        index = self._index
        unknown = [name for name in names if name not in index]
        if unknown and not self.ignore_unknown_joints:
            return None, 'unknown_names', (f'unknown joint names {unknown[:6]}; joint_names '
                                           f'expects {self.joint_names} (or set '
                                           'input.ignore_unknown_joints)')
        legs = [name for name in names if name in index]
        if len(set(legs)) != len(legs):
            return None, 'duplicate_names', 'duplicate joint names'
        missing = [name for name in self.joint_names if name not in set(legs)]
        if missing:
            return None, 'missing_names', (f'missing joints {missing[:6]} (joint_names '
                                           f'expects {self.joint_names})')
        position = {name: k for k, name in enumerate(names) if name in index}
        return [position[name] for name in self.joint_names], '', ''

    def leg_rates(self, velocities: Sequence[float]) -> Optional[List[float]]:
        """Return the legs' velocities in leg order, or None (not one finite value per name)."""
        if len(velocities) != len(self.matched_names or ()):
            return None
        rates = [velocities[k] for k in self.order]
        return rates if all(abs(rate) < float('inf') for rate in rates) else None
