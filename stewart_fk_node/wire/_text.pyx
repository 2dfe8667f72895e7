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
Numbers as text and CDR strings, compiled: see :mod:`.text` (why not Python's formatting).

Each ``put_*`` writes at ``pos`` of ``out`` and returns the position after it; the buffer
must have room (a number takes at most 24 bytes). Every integer here is >= 0 where it is
divided (C's and Python's division agree there).
"""

from libc.math cimport copysign, fabs, floor, isinf, log10, rint
from libc.stdint cimport int64_t

# 10^0 ... 10^22: every one exact in a double, a load not a pow().
cdef double POW10[23]
cdef int _k
for _k in range(23):
    POW10[_k] = 10.0 ** _k


cdef int64_t put_text(unsigned char* out, int64_t pos, const unsigned char* text,
                      int64_t length) noexcept nogil:
    """Write ``length`` bytes of ``text``."""
    cdef int64_t k
    for k in range(length):
        out[pos + k] = text[k]
    return pos + length


cdef int64_t put_int(unsigned char* out, int64_t pos, int64_t value) noexcept nogil:
    """Write a decimal integer."""
    cdef int64_t digits = 1, rest, end, k
    if value < 0:
        out[pos] = 45  # '-'
        pos += 1
        value = -value
    rest = value // 10
    while rest:
        digits += 1
        rest //= 10
    end = pos + digits
    for k in range(digits):  # the last digit first: one division a digit, no powers
        out[end - 1 - k] = <unsigned char>(48 + value % 10)
        value //= 10
    return end


cdef double scaled(double x, int64_t k) noexcept nogil:
    """Return x 10^k, for k where 10^k alone would overflow or lose digits too."""
    while k > 22:
        x *= 1e22
        k -= 22
    while k < -22:
        x /= 1e22
        k += 22
    return x * POW10[k] if k >= 0 else x / POW10[-k]


cdef int64_t put_fixed(unsigned char* out, int64_t pos, double x,
                       int64_t decimals) noexcept nogil:
    """Write finite ``x`` >= 0 with ``decimals`` digits after the point."""
    cdef double value = rint(scaled(x, decimals))
    cdef double unit = scaled(1.0, decimals)
    cdef double whole = floor(value / unit)
    cdef int64_t fraction, k
    pos = put_int(out, pos, <int64_t>whole)
    if decimals:
        out[pos] = 46  # '.'
        fraction = <int64_t>(value - whole * unit)
        for k in range(decimals):
            out[pos + decimals - k] = <unsigned char>(48 + fraction % 10)
            fraction //= 10
        pos += decimals + 1
    return pos


cdef int64_t put_positional(unsigned char* out, int64_t pos, int64_t mantissa, int64_t used,
                            int64_t exponent) noexcept nogil:
    """Write the ``used`` digits of ``mantissa`` as d.ddd x 10^exponent in positional form."""
    cdef int64_t scale = 1, k
    if exponent < 0:
        out[pos] = 48
        out[pos + 1] = 46
        pos += 2
        for k in range(-exponent - 1):
            out[pos] = 48
            pos += 1
    for k in range(used - 1):  # 10^(used - 1): the leading digit's place
        scale *= 10
    for k in range(max(used, exponent + 1)):
        if k == exponent + 1 and exponent >= 0:
            out[pos] = 46
            pos += 1
        if k < used:
            out[pos] = <unsigned char>(48 + (mantissa // scale) % 10)
            scale //= 10
        else:
            out[pos] = 48
        pos += 1
    return pos


cdef int64_t put_general(unsigned char* out, int64_t pos, double x,
                         int64_t digits) noexcept nogil:
    """Write finite ``x`` >= 0 to ``digits`` significant digits, trailing zeros dropped."""
    cdef int64_t exponent, mantissa, used, limit = 1, k
    if x == 0.0:
        out[pos] = 48
        return pos + 1
    exponent = <int64_t>floor(log10(x))
    if scaled(1.0, exponent) > x:  # log10 rounded up across a power of ten
        exponent -= 1
    mantissa = <int64_t>rint(scaled(x, digits - 1 - exponent))
    for k in range(digits):
        limit *= 10
    if mantissa >= limit:  # rounded up to the next power of ten
        mantissa //= 10
        exponent += 1
    used = digits
    while used > 1 and mantissa % 10 == 0:  # trailing zeros
        mantissa //= 10
        used -= 1
    if -4 <= exponent < digits:
        return put_positional(out, pos, mantissa, used, exponent)
    pos = put_positional(out, pos, mantissa, used, 0)
    out[pos] = 101  # 'e'
    out[pos + 1] = 45 if exponent < 0 else 43
    pos += 2
    if exponent < 0:
        exponent = -exponent
    if exponent < 10:
        out[pos] = 48
        pos += 1
    return put_int(out, pos, exponent)


cdef int64_t put_number(unsigned char* out, int64_t pos, double x, int64_t places,
                        bint fixed) noexcept nogil:
    """
    Write ``x`` as C's ``%.<places>f`` if ``fixed``, else as its ``%.<places>g``.

    'nan', 'inf' and '-inf' as C writes them; the sign of -0.0 is kept.
    """
    if x != x:
        return put_text(out, pos, b'nan', 3)
    if x < 0.0 or (x == 0.0 and copysign(1.0, x) < 0.0):
        out[pos] = 45  # '-'
        pos += 1
    if isinf(x):
        return put_text(out, pos, b'inf', 3)
    if fixed:
        return put_fixed(out, pos, fabs(x), places)
    return put_general(out, pos, fabs(x), places)


cdef int64_t begin_string(unsigned char* out, int64_t pos) noexcept nogil:
    """Start a CDR string: pad to 4 (from after the encapsulation); return where data go."""
    while (pos - 4) % 4:
        out[pos] = 0
        pos += 1
    return pos + 4


cdef int64_t end_string(unsigned char* out, int64_t data_at, int64_t pos) noexcept nogil:
    """End the string begun at ``data_at``: its NUL, and its length before it."""
    cdef int64_t length = pos + 1 - data_at, k
    out[pos] = 0
    for k in range(4):
        out[data_at - 4 + k] = (length >> (8 * k)) & 0xFF
    return pos + 1


cdef int64_t put_string(unsigned char* out, int64_t pos, const unsigned char* text,
                        int64_t length) noexcept nogil:
    """Write ``text`` as a CDR string."""
    cdef int64_t data_at = begin_string(out, pos)
    return end_string(out, data_at, put_text(out, data_at, text, length))


# -- Python face: the same writers on a uint8 array (text.py, the tests) --

def py_put_text(unsigned char[::1] out, int64_t pos, const unsigned char[::1] text):
    """Write the bytes of ``text`` at ``pos``; return the position after them."""
    return put_text(&out[0], pos, &text[0] if text.shape[0] else NULL, text.shape[0])


def py_put_int(unsigned char[::1] out, int64_t pos, int64_t value):
    """Write a decimal integer at ``pos``; return the position after it."""
    return put_int(&out[0], pos, value)


def py_put_number(unsigned char[::1] out, int64_t pos, double x, int64_t places, bint fixed):
    """Write ``x`` as %.<places>f (``fixed``) or %.<places>g at ``pos``; the end."""
    return put_number(&out[0], pos, x, places, fixed)


def py_begin_string(unsigned char[::1] out, int64_t pos):
    """Start a CDR string at ``pos``; return where its data go."""
    return begin_string(&out[0], pos)


def py_end_string(unsigned char[::1] out, int64_t data_at, int64_t pos):
    """End the string begun at ``data_at``; return the position after its NUL."""
    return end_string(&out[0], data_at, pos)


def py_put_string(unsigned char[::1] out, int64_t pos, const unsigned char[::1] text):
    """Write ``text`` as a CDR string at ``pos``; return the position after it."""
    return put_string(&out[0], pos, &text[0] if text.shape[0] else NULL, text.shape[0])


def number_text(double x, int64_t places, bint fixed):
    """Return ``x`` as :func:`put_number` writes it (``fixed``: %.<places>f, else %.<places>g)."""
    cdef unsigned char buffer[48]
    cdef int64_t end = put_number(buffer, 0, x, places, fixed)
    return buffer[:end].decode()
