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

"""FKSolver.solve_batch: every row as solve() would solve it, in one compiled call."""

from geometries import seven_legs
import numpy as np
import pytest
from stewart_fk_node.core import (BatchResult, FKSolver, inverse_kinematics, paper_preset,
                                  Status)
from stewart_fk_node.core.batch import batch_of
from stewart_fk_node.core.trajectories import sample
from stewart_fk_node.guess.network import load_initial_guess


def _stream(geometry):
    """Return steps (jumps), eq23, bad rows and an out-of-workspace pose: one stream."""
    times = np.arange(0.0, 3.0, 0.002)
    rows = [sample('steps', geometry, times)[0][::7],
            sample('eq23', geometry, times)[0][::5]]
    outside = geometry.workspace_centre.copy()
    outside[5] = geometry.workspace_max[5] + 0.01
    n = geometry.n_legs
    bad = [np.full(n, np.nan), np.full(n, 1e300), np.full(n, -10.0),
           inverse_kinematics(geometry, outside)]
    stream = np.concatenate(rows[:1] + [np.array(bad)] + rows[1:] + [np.array(bad[:1])])
    rng = np.random.default_rng(3)
    random = inverse_kinematics(geometry, geometry.random_poses(40, rng))
    return np.concatenate([stream, random, stream[:20]])


def _one_by_one(make, stream):
    solver = make()
    return batch_of([solver.solve(np.array(values)) for values in stream], np.zeros(len(stream)))


def _same(batch, expected):
    assert batch.status == expected.status
    assert batch.guess == expected.guess
    for name in ('iterations', 'gnrmd_iterations', 'simplified_iterations', 'factorizations',
                 'cold_start'):
        np.testing.assert_array_equal(getattr(batch, name), getattr(expected, name), name)
    np.testing.assert_allclose(batch.pose, expected.pose, rtol=0, atol=1e-12)
    finite = np.isfinite(expected.residual_max_m)
    np.testing.assert_array_equal(np.isfinite(batch.residual_max_m), finite)
    np.testing.assert_allclose(batch.residual_max_m[finite], expected.residual_max_m[finite],
                               rtol=1e-9, atol=1e-18)


@pytest.mark.parametrize('guess', ['network', 'centre'])
@pytest.mark.parametrize('options', [{}, {'warm_start': False}, {'max_iterations': 3},
                                     {'branch_guard_ratio': 0.5, 'jump_threshold_m': 0.0}],
                         ids=['defaults', 'cold', 'budget3', 'guard'])
def test_each_row_is_solved_as_solve_solves_it(guess, options):
    geometry = paper_preset()
    network = load_initial_guess('', geometry)[0] if guess == 'network' else None
    assert guess == 'centre' or network.packed is not None

    def make():
        return FKSolver(geometry, initial_guess=network, **options)

    stream = _stream(geometry)
    expected = _one_by_one(make, stream)
    batch = make().solve_batch(stream)
    _same(batch, expected)
    assert {Status.CONVERGED, Status.INVALID_INPUT} <= set(batch.status)
    assert batch.cold_start.sum() > 5
    assert np.all(batch.solve_time_s > 0) and np.all(batch.solve_time_s < 1.0)
    np.testing.assert_array_equal(batch.success,
                                  [s is Status.CONVERGED for s in expected.status])


def test_state_carries_into_the_next_solve_and_lengths_and_order_are_read():
    geometry = seven_legs()
    order = [3, 0, 6, 1, 5, 2, 4]
    times = np.arange(0.0, 1.0, 0.002)
    lengths = sample('eq23', geometry, times)[0] + geometry.home_lengths
    stream = np.empty_like(lengths)
    stream[:, order] = lengths  # leg i's value at values[order[i]]

    def make():
        solver = FKSolver(geometry, input_lengths=True)
        solver.input_order = order
        return solver

    expected = _one_by_one(make, stream)
    solver = make()
    first = solver.solve_batch(stream[:100])
    assert first.cold_start.tolist() == [True] + [False] * 99
    rest = solver.solve_batch(stream[100:])
    assert not rest.cold_start[0]  # carried P_pre from the first batch
    both = BatchResult(*[np.concatenate([a, b]) if isinstance(a, np.ndarray) else a + b
                         for a, b in zip(first, rest)])
    _same(both, expected)
    assert solver.solve(stream[-1]).guess == 'previous'


def test_a_guess_called_from_python_solves_row_by_row():
    geometry = paper_preset()
    calls = []

    def guess(measured):
        calls.append(measured)
        return None  # no guess: the centre

    stream = _stream(geometry)[:60]
    batch = FKSolver(geometry, initial_guess=guess).solve_batch(stream)
    _same(batch, _one_by_one(lambda: FKSolver(geometry), stream))
    assert len(calls) == int(np.sum(batch.cold_start)) - batch.status.count(
        Status.INVALID_INPUT)


@pytest.mark.parametrize('values', [np.zeros((3, 5)), np.zeros((2, 3, 6)), [[0.1] * 7]])
def test_a_batch_of_the_wrong_shape_is_refused(values):
    with pytest.raises(ValueError, match=r'values: expected shape \(m, 6\)'):
        FKSolver(paper_preset()).solve_batch(values)


def test_one_row_and_an_empty_batch():
    solver = FKSolver(paper_preset())
    one = solver.solve_batch(np.full(6, 0.1))
    assert one.pose.shape == (1, 6) and one.status == (Status.CONVERGED,)
    empty = solver.solve_batch(np.zeros((0, 6)))
    assert empty.pose.shape == (0, 6) and empty.status == ()
