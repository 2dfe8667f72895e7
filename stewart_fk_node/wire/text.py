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
Numbers as text and CDR strings, written by compiled code into a byte buffer.

The compiled code is ``_text.pyx``; this module is its Python face.

diagnostic_msgs/KeyValue values are strings: the per-cycle stats are formatted here, by the
compiled cycle and (through :func:`general_text` and :func:`fixed_text`) by the general way
alike, so both write the same characters. :func:`put_number` is C's ``%.<digits>g`` or its
``%.<decimals>f``, rounded half to even from the double scaled by a power of ten: Python's
own formatting rounds the exact binary value instead, which differs only when the scaled
value lies within an ulp of a tie.

Each ``put_*`` writes at ``pos`` of ``out`` (uint8) and returns the position after it; the
buffer must have room (a number takes at most 24 bytes).
"""

from . import _text


# The compiled writers (see _text.pyx) on uint8 arrays, for Python callers.
put_text = _text.py_put_text
put_int = _text.py_put_int
put_number = _text.py_put_number
begin_string = _text.py_begin_string
end_string = _text.py_end_string
put_string = _text.py_put_string


def general_text(x: float, digits: int) -> str:
    """Return ``x`` as :func:`put_number` writes it to ``digits`` significant digits."""
    return _text.number_text(float(x), digits, False)


def fixed_text(x: float, decimals: int) -> str:
    """Return ``x`` as :func:`put_number` writes it with ``decimals`` (|x| below 1e17)."""
    return _text.number_text(float(x), decimals, True)
