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

"""Numbers as text for the stats, as the compiled cycle and the general way write them."""

from decimal import Decimal
import math
import time

import numpy as np
import pytest
from stewart_fk_node.core.clock import monotonic_ns, realtime_ns
from stewart_fk_node.wire.text import fixed_text, general_text


def _near_tie(value, digits):
    """Whether ``value`` to ``digits`` significant digits lies within 1e-9 of a tie."""
    if not math.isfinite(value) or value == 0.0:
        return False
    exact = abs(Decimal(value))
    scaled = exact.scaleb(digits - 1 - exact.adjusted())
    return abs(scaled - int(scaled) - Decimal('0.5')) < Decimal('1e-9')


@pytest.mark.parametrize('digits', [1, 3, 4, 6])
def test_general_text_is_pythons_g_format_but_at_ties(digits):
    rng = np.random.default_rng(digits)
    values = (10.0 ** rng.uniform(-320, 308, 5000) * rng.choice([-1.0, 1.0], 5000)).tolist()
    values += [0.0, -0.0, 1e-4, 1.0, 10.0, 123456.0, 1234567.0, 1e-5, 9.99951, math.nan,
               math.inf, -math.inf, 5e-324, 1.7976931348623157e308, 1e16, 1e23]
    for value in values:
        if not _near_tie(value, digits):
            assert general_text(value, digits) == f'{value:.{digits}g}', value


def test_fixed_text_is_pythons_f_format_but_at_ties():
    rng = np.random.default_rng(7)
    for value in rng.uniform(0.0, 5000.0, 5000).tolist() + [0.0, 0.04, -0.04, 1e10]:
        for decimals in (0, 1, 3):
            scaled = abs(value) * 10 ** decimals
            if abs(scaled - math.floor(scaled) - 0.5) > 1e-9:
                assert fixed_text(value, decimals) == f'{value:.{decimals}f}', value
    assert fixed_text(math.nan, 1) == 'nan' and fixed_text(-math.inf, 1) == '-inf'


def test_the_compiled_clock_is_time_monotonic_ns():
    before = time.monotonic_ns()
    now = monotonic_ns()
    after = time.monotonic_ns()
    assert before <= now <= after


def test_the_compiled_realtime_clock_is_time_time_ns():
    before = time.time_ns()
    now = realtime_ns()
    after = time.time_ns()
    assert before <= now <= after


def test_put_int_is_str_of_the_integer():
    from stewart_fk_node.wire.text import put_int
    buffer = np.zeros(32, dtype=np.uint8)
    rng = np.random.default_rng(3)
    values = [0, 1, 9, 10, 99, 100, -1, -10, 2**62, -(2**62), 10**18]
    values += rng.integers(-10**12, 10**12, 2000).tolist()
    for value in values:
        assert buffer[:put_int(buffer, 0, value)].tobytes().decode() == str(value), value
