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
Which stamp an input's outputs carry (``input.stamp``), and what to say of a driver's clock.

Plain data and rules (no ROS import): the node asks :meth:`InputStamps.by_node` of each
serialized input before it solves it and reads its clock only then; replay takes the bag's
receive time instead of the clock.
"""

from __future__ import annotations

from typing import Callable, Optional

STAMP_MODES = ('header', 'receipt', 'auto')
# The modes as the compiled cycle takes them (cycle.fast_path.joint_state_cycle).
STAMP_HEADER, STAMP_RECEIPT, STAMP_AUTO = range(3)
# A serialized message's header stamp: sec (int32) and nanosec (uint32) after the 4-byte
# encapsulation; all zero in both byte orders for an unstamped driver.
_STAMP = slice(4, 12)
_ZERO_STAMP = bytes(8)


def _header(raw: bytes) -> bool:
    return False


def _receipt(raw: bytes) -> bool:
    return True


def _unstamped(raw: bytes) -> bool:
    return raw[_STAMP] == _ZERO_STAMP


_BY_NODE = {'header': _header, 'receipt': _receipt, 'auto': _unstamped}


class InputStamps:
    """
    The stamp each input carries out.

    ``header``: the JointState's header stamp, always. ``receipt``: the node's clock when the
    input arrived. ``auto``: the header's stamp when it is not zero, else the receipt time.

    :param mode: one of :data:`STAMP_MODES`.
    :param max_stamp_age_s: a header stamp further than this from the node's clock is
        reported once (:meth:`age_warning`); 0 = never.
    :raises ValueError: naming ``input.stamp`` or ``input.max_stamp_age``.
    """

    def __init__(self, mode: str, max_stamp_age_s: float) -> None:
        if mode not in STAMP_MODES:
            raise ValueError(f'input.stamp: one of {STAMP_MODES}, got {mode!r}')
        if not max_stamp_age_s >= 0.0:
            raise ValueError(f'input.max_stamp_age: >= 0 s, got {max_stamp_age_s!r}')
        self.mode = mode
        self.code = STAMP_MODES.index(mode)  # STAMP_HEADER, STAMP_RECEIPT or STAMP_AUTO
        # by_node(raw): whether the serialized input ``raw`` is stamped with its receipt
        # time. One plain function per mode: it runs for every input.
        self.by_node: Callable[[bytes], bool] = _BY_NODE[mode]
        # Whether the last input was stamped with its receipt time (kept by note()).
        self.last_by_node = mode == 'receipt'
        self._max_age_ns = int(max_stamp_age_s * 1e9)
        self._said_unstamped = False
        self._said_age = False

    def note(self, by_node: bool) -> Optional[str]:
        """
        Take note of how an input was stamped.

        :return: the one INFO line of the first unstamped input in ``auto``, else None.
        """
        self.last_by_node = by_node
        if not by_node or self.mode != 'auto' or self._said_unstamped:
            return None
        self._said_unstamped = True
        return ('the driver does not stamp its JointState (header stamp 0): the outputs are '
                "stamped with the node's clock on arrival (input.stamp 'auto'; 'header' keeps "
                'the 0)')

    def age_warning(self, header_ns: int, clock_ns: int) -> Optional[str]:
        """
        Return the one WARN line for a header stamp far from the node's clock, else None.

        :param header_ns: a driver's header stamp (ns); 0 (unstamped) is never far.
        :param clock_ns: the node's clock when that input arrived (ns).
        """
        if self._said_age or not self._max_age_ns or header_ns == 0:
            return None
        offset_ns = header_ns - clock_ns
        if abs(offset_ns) <= self._max_age_ns:
            return None
        self._said_age = True
        keep = ("set input.stamp 'receipt' to stamp them on arrival" if self.mode != 'receipt'
                else '')
        return (f"the driver's stamps are {offset_ns * 1e-9:+.3f} s from the node's clock "
                f'(input.max_stamp_age {self._max_age_ns * 1e-9:g} s): another clock, e.g. '
                f'time since boot; the outputs keep them{"; " + keep if keep else ""}')

    @property
    def watching_age(self) -> bool:
        """Return whether :meth:`age_warning` may still warn (it warns once)."""
        return bool(self._max_age_ns) and not self._said_age

    @property
    def source(self) -> str:
        """Return the stamp in force for /diagnostics: header, receipt or auto's last choice."""
        if self.mode != 'auto':
            return self.mode
        return 'auto: receipt' if self.last_by_node else 'auto: header'
