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

diagnostic_msgs/KeyValue values are strings: the per-cycle stats are formatted here, by the
compiled cycle and (through :func:`general_text` and :func:`fixed_text`) by the general way
alike, so both write the same characters. :func:`put_number` is C's ``%.<digits>g`` or its
``%.<decimals>f``, rounded half to even from the double scaled by a power of ten: Python's
own formatting rounds the exact binary value instead, which differs only when the scaled
value lies within an ulp of a tie.

Each ``put_*`` writes at ``pos`` of ``out`` (uint8) and returns the position after it; the
buffer must have room (a number takes at most 24 bytes).
"""

import math

from numba import njit, types
import numpy as np

_OUT = types.uint8[::1]
_TEXT = types.Array(types.uint8, 1, 'C', readonly=True)

_NAN = np.frombuffer(b'nan', dtype=np.uint8)
_INF = np.frombuffer(b'inf', dtype=np.uint8)
# 10^0 ... 10^22: every one exact in a double (and so equal to 10.0 ** k), a load not a pow().
_POW10 = np.array([10.0 ** k for k in range(23)])


@njit(types.int64(_OUT, types.int64, _TEXT), cache=True, nogil=True)
def put_text(out, pos, text):
    """Write the bytes of ``text``."""
    for k in range(text.shape[0]):
        out[pos + k] = text[k]
    return pos + text.shape[0]


@njit(types.int64(_OUT, types.int64, types.int64), cache=True, nogil=True)
def put_int(out, pos, value):
    """Write a decimal integer."""
    if value < 0:
        out[pos] = 45  # '-'
        pos += 1
        value = -value
    digits = 1
    rest = value // 10
    while rest:
        digits += 1
        rest //= 10
    end = pos + digits
    for k in range(digits):  # the last digit first: one division a digit, no powers
        out[end - 1 - k] = 48 + value % 10
        value //= 10
    return end


@njit(types.float64(types.float64, types.int64), cache=True, nogil=True)
def _scaled(x, k):
    """Return x 10^k, for k where 10^k alone would overflow or lose digits too."""
    while k > 22:
        x *= 1e22
        k -= 22
    while k < -22:
        x /= 1e22
        k += 22
    return x * _POW10[k] if k >= 0 else x / _POW10[-k]


@njit(types.int64(_OUT, types.int64, types.float64, types.int64), cache=True, nogil=True)
def _put_fixed(out, pos, x, decimals):
    """Write finite ``x`` >= 0 with ``decimals`` digits after the point."""
    scaled = np.rint(_scaled(x, decimals))
    unit = _scaled(1.0, decimals)
    whole = math.floor(scaled / unit)
    pos = put_int(out, pos, np.int64(whole))
    if decimals:
        out[pos] = 46  # '.'
        fraction = np.int64(scaled - whole * unit)
        for k in range(decimals):
            out[pos + decimals - k] = 48 + fraction % 10
            fraction //= 10
        pos += decimals + 1
    return pos


@njit(types.int64(_OUT, types.int64, types.int64, types.int64, types.int64), cache=True,
      nogil=True)
def _put_positional(out, pos, mantissa, used, exponent):
    """Write the ``used`` digits of ``mantissa`` as d.ddd x 10^exponent in positional form."""
    if exponent < 0:
        out[pos] = 48
        out[pos + 1] = 46
        pos += 2
        for _ in range(-exponent - 1):
            out[pos] = 48
            pos += 1
    scale = np.int64(1)
    for _ in range(used - 1):  # 10^(used - 1): the leading digit's place
        scale *= 10
    for k in range(max(used, exponent + 1)):
        if k == exponent + 1 and exponent >= 0:
            out[pos] = 46
            pos += 1
        if k < used:
            out[pos] = 48 + (mantissa // scale) % 10
            scale //= 10
        else:
            out[pos] = 48
        pos += 1
    return pos


@njit(types.int64(_OUT, types.int64, types.float64, types.int64), cache=True, nogil=True)
def _put_general(out, pos, x, digits):
    """Write finite ``x`` >= 0 to ``digits`` significant digits, trailing zeros dropped."""
    if x == 0.0:
        out[pos] = 48
        return pos + 1
    exponent = int(math.floor(math.log10(x)))
    if _scaled(1.0, exponent) > x:  # log10 rounded up across a power of ten
        exponent -= 1
    mantissa = np.int64(np.rint(_scaled(x, digits - 1 - exponent)))
    if mantissa >= 10 ** digits:  # rounded up to the next power of ten
        mantissa //= 10
        exponent += 1
    used = digits
    while used > 1 and mantissa % 10 == 0:  # trailing zeros
        mantissa //= 10
        used -= 1
    if -4 <= exponent < digits:
        return _put_positional(out, pos, mantissa, used, exponent)
    pos = _put_positional(out, pos, mantissa, used, 0)
    out[pos] = 101  # 'e'
    out[pos + 1] = 45 if exponent < 0 else 43
    pos += 2
    if abs(exponent) < 10:
        out[pos] = 48
        pos += 1
    return put_int(out, pos, abs(exponent))


@njit(types.int64(_OUT, types.int64, types.float64, types.int64, types.boolean), cache=True,
      nogil=True)
def put_number(out, pos, x, places, fixed):
    """
    Write ``x`` as C's ``%.<places>f`` if ``fixed``, else as its ``%.<places>g``.

    'nan', 'inf' and '-inf' as C writes them; the sign of -0.0 is kept.
    """
    if x != x:
        return put_text(out, pos, _NAN)
    if x < 0.0 or (x == 0.0 and math.copysign(1.0, x) < 0.0):
        out[pos] = 45  # '-'
        pos += 1
    if math.isinf(x):
        return put_text(out, pos, _INF)
    if fixed:
        return _put_fixed(out, pos, abs(x), places)
    return _put_general(out, pos, abs(x), places)


@njit(types.int64(_OUT, types.int64), cache=True, nogil=True)
def begin_string(out, pos):
    """Start a CDR string: pad to 4 (from after the encapsulation); return where data go."""
    while (pos - 4) % 4:
        out[pos] = 0
        pos += 1
    return pos + 4


@njit(types.int64(_OUT, types.int64, types.int64), cache=True, nogil=True)
def end_string(out, data_at, pos):
    """End the string begun at ``data_at``: its NUL, and its length before it."""
    out[pos] = 0
    length = pos + 1 - data_at
    for k in range(4):
        out[data_at - 4 + k] = (length >> (8 * k)) & 0xFF
    return pos + 1


@njit(types.int64(_OUT, types.int64, _TEXT), cache=True, nogil=True)
def put_string(out, pos, text):
    """Write ``text`` as a CDR string."""
    data_at = begin_string(out, pos)
    return end_string(out, data_at, put_text(out, data_at, text))


def general_text(x: float, digits: int) -> str:
    """Return ``x`` as :func:`put_number` writes it to ``digits`` significant digits."""
    buffer = np.zeros(32, dtype=np.uint8)
    return buffer[:put_number(buffer, 0, float(x), digits, False)].tobytes().decode()


def fixed_text(x: float, decimals: int) -> str:
    """Return ``x`` as :func:`put_number` writes it with ``decimals`` (|x| below 1e17)."""
    buffer = np.zeros(48, dtype=np.uint8)
    return buffer[:put_number(buffer, 0, float(x), decimals, True)].tobytes().decode()
