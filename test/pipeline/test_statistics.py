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

"""The diagnostics' period figures: plain-Python statistics equal to numpy's."""

import numpy as np
import pytest
from stewart_fk_node.pipeline import percentile, Statistics


@pytest.mark.parametrize('size', [1, 2, 7, 100, 501])
@pytest.mark.parametrize('q', [0.0, 50.0, 99.0, 99.9, 100.0])
def test_percentile_is_numpys_linear(size, q):
    values = np.random.default_rng(size).lognormal(size=size)
    np.testing.assert_allclose(percentile(sorted(values.tolist()), q),
                               np.percentile(values, q), rtol=1e-12)


@pytest.mark.parametrize('values, q, message', [
    ([], 50.0, 'values_sorted'),
    ([1.0], -1.0, 'q'),
    ([1.0], 100.5, 'q'),
])
def test_percentile_refuses_bad_arguments(values, q, message):
    with pytest.raises(ValueError, match=message):
        percentile(values, q)


def test_snapshot_figures_equal_numpys_and_reset():
    rng = np.random.default_rng(3)
    stats = Statistics()
    times_s = rng.lognormal(-12.0, 0.5, size=500)
    gnrmd_iterations = rng.integers(0, 4, size=500)
    simplified_iterations = rng.integers(0, 3, size=500)
    for t, g, s in zip(times_s, gnrmd_iterations, simplified_iterations):
        stats.record_solved(int(g), int(s), 1, 1e-9, 10.0, float(t))
    snap = stats.snapshot()
    assert snap.inputs == snap.solves == 500
    np.testing.assert_allclose(snap.solve_time_mean_us, 1e6 * times_s.mean(), rtol=1e-12)
    np.testing.assert_allclose(snap.solve_time_p99_us, 1e6 * np.percentile(times_s, 99),
                               rtol=1e-12)
    np.testing.assert_allclose(snap.solve_time_max_us, 1e6 * times_s.max(), rtol=1e-12)
    for name, values in (('gnrmd_iterations', gnrmd_iterations),
                         ('simplified_iterations', simplified_iterations)):
        np.testing.assert_allclose(getattr(snap, f'{name}_mean'), values.mean(), rtol=1e-12)
        assert getattr(snap, f'{name}_max') == values.max()
    empty = stats.snapshot()  # a new period: nothing counted yet
    assert empty.inputs == 0 and empty.solve_time_p99_us == 0.0
    assert empty.gnrmd_iterations_max == 0


def test_lost_inputs_are_counted_per_period_and_in_total():
    stats = Statistics()
    stats.record_lost(3)
    stats.record_lost(2)
    assert stats.snapshot().inputs_lost == 5
    assert stats.snapshot().inputs_lost == 0 and stats.total_lost == 5
