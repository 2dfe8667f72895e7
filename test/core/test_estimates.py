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
The compiled estimates against the numpy reference, and the accuracy of a reused J+.

The Monte Carlo check of the compiled covariance is test_uncertainty's, run for both.
"""

from geometries import irregular, seven_legs
import numpy as np
import pytest
from stewart_fk_node.core import estimates, FKSolver, kernel, paper_preset
from stewart_fk_node.core.estimates import ESTIMATE_TOLERANCE, NO_C, OWN_C, SOLVER_C
from stewart_fk_node.core.trajectories import sample
from stewart_fk_node.core.uncertainty import (length_variances, pose_covariance,
                                              pose_sensitivity, twist_from_poses,
                                              twist_from_rates)

GEOMETRIES = {'paper': paper_preset(), 'irregular': irregular(5), 'seven_legs': seven_legs()}
POSE = np.array([0.15, -0.1, 0.2, 0.05, -0.08, 0.25])


def _legs(geometry):
    return kernel.leg_table(geometry.platform_points, geometry.base_points,
                            geometry.home_lengths)


def _have_cols(arrays):
    return arrays.vectors[kernel.STATE, kernel.HAVE_COLS] != 0.0


def _own_pinv(geometry, pose):
    """Return (C by columns, est) renewed at ``pose`` by serving_pinv."""
    n = geometry.n_legs
    est = estimates.estimate_array(n)
    empty = np.zeros((n, 6))
    which = estimates.serving_pinv(_legs(geometry), pose, empty, empty, False, est,
                                   np.zeros((6, 6 + n)))
    assert which == OWN_C and est[3 * n, estimates.RENEWALS] == 1
    return est[n:2 * n], est


@pytest.mark.parametrize('name', sorted(GEOMETRIES))
def test_compiled_covariance_and_twist_equal_the_numpy_reference(name):
    geometry = GEOMETRIES[name]
    n = geometry.n_legs
    cols, _ = _own_pinv(geometry, POSE)
    reference, _ = pose_sensitivity(geometry, POSE)
    np.testing.assert_allclose(cols.T, reference, rtol=0, atol=1e-12 * np.abs(reference).max())
    variances = length_variances(np.linspace(1e-5, 3e-5, n), n)
    out = np.zeros(36)
    estimates.covariance(cols, POSE, variances, np.zeros((6, 6 + n)), out)
    expected = pose_covariance(reference, POSE, variances)
    np.testing.assert_allclose(out.reshape(6, 6), expected, rtol=0,
                               atol=1e-10 * np.abs(expected).max())
    rates = np.linspace(-0.02, 0.03, n)
    twist = np.zeros(6)
    estimates.twist_from_rates(cols, POSE, rates, twist)
    np.testing.assert_allclose(twist, np.concatenate(twist_from_rates(reference, POSE, rates)),
                               rtol=0, atol=1e-12)


def test_twist_from_poses_equals_the_numpy_reference_and_refuses_no_interval():
    later = POSE + np.array([0.002, -0.001, 0.003, 0.0005, 0.0002, -0.0004])
    twist = np.zeros(6)
    assert estimates.twist_from_poses(POSE, later, 0.002, twist)
    np.testing.assert_allclose(twist, np.concatenate(twist_from_poses(POSE, later, 0.002)),
                               rtol=1e-12, atol=1e-14)
    assert estimates.twist_from_poses(POSE, POSE, 0.002, twist)
    np.testing.assert_array_equal(twist, 0.0)
    assert not estimates.twist_from_poses(POSE, later, 0.0, twist)


def test_a_j_plus_serves_while_rho_is_small_and_is_renewed_past_it():
    geometry = GEOMETRIES['paper']
    legs = _legs(geometry)
    cols, est = _own_pinv(geometry, POSE)
    work = np.zeros((6, 12))
    none = np.zeros((6, 6))
    near = POSE + 1e-6
    assert estimates.serving_pinv(legs, near, none, none, False, est, work) == OWN_C
    assert est[18, estimates.RENEWALS] == 1  # reused, not renewed
    far = POSE + np.array([0.0, 0.0, 0.0, 0.01, 0.0, 0.0])
    rho = estimates.staleness(est[12:18], est[0:6], cols)  # J(near) was left in est
    assert rho <= ESTIMATE_TOLERANCE
    assert estimates.serving_pinv(legs, far, none, none, False, est, work) == OWN_C
    assert est[18, estimates.RENEWALS] == 2
    np.testing.assert_allclose(cols.T, pose_sensitivity(geometry, far)[0], atol=1e-12)


def test_the_solvers_own_pair_serves_first_and_is_never_changed():
    geometry = GEOMETRIES['paper']
    solver = FKSolver(geometry)
    assert solver.solve(np.full(6, 0.17)).success
    arrays = solver.kernel_arrays
    cols_before, jac_before = arrays.cols.copy(), arrays.jac.copy()
    est = estimates.estimate_array(6)
    pose = np.asarray(solver.previous_pose)
    which = estimates.serving_pinv(_legs(geometry), pose, arrays.cols, arrays.jac,
                                   _have_cols(arrays), est, np.zeros((6, 12)))
    assert which == SOLVER_C and est[18, estimates.RENEWALS] == 0
    np.testing.assert_array_equal(arrays.cols, cols_before)
    np.testing.assert_array_equal(arrays.jac, jac_before)


def test_a_singular_pose_gives_no_estimate():
    geometry = GEOMETRIES['paper']
    est = estimates.estimate_array(6)
    flat = np.array([0.0, 0.0, 0.0, 0.0, 0.0, geometry.base_points[0, 2]])  # in the base
    none = np.zeros((6, 6))
    assert estimates.serving_pinv(_legs(geometry), flat, none, none, False, est,
                                  np.zeros((6, 12))) == NO_C
    assert est[18, estimates.HAVE_OWN] == 0


@pytest.mark.parametrize('name', sorted(GEOMETRIES))
def test_the_j_plus_used_along_a_trajectory_keeps_the_stated_accuracy(name):
    # Warm cycles at 2 kHz along the sweep: the J+ the estimates used is within 2 rho
    # (<= 0.2 %) of J+ at the solved pose, relative in the 1-norm.
    geometry = GEOMETRIES[name]
    n = geometry.n_legs
    solver = FKSolver(geometry)
    arrays = solver.kernel_arrays
    legs = _legs(geometry)
    est = estimates.estimate_array(n)
    work = np.zeros((6, 6 + n))
    lengths, _ = sample('eq23', geometry, np.arange(4000) / 2000.0)
    worst = 0.0
    for row in lengths:
        result = solver.solve(row)
        assert result.success
        pose = np.asarray(result.pose)
        which = estimates.serving_pinv(legs, pose, arrays.cols, arrays.jac,
                                       _have_cols(arrays), est, work)
        used = (arrays.cols if which == SOLVER_C else est[n:2 * n]).T
        exact, _ = pose_sensitivity(geometry, pose)
        worst = max(worst, np.abs(used - exact).sum(axis=0).max()
                    / np.abs(exact).sum(axis=0).max())
    assert worst <= 2 * ESTIMATE_TOLERANCE
    assert est[3 * n, estimates.RENEWALS] < 0.8 * len(lengths)  # reused at times
    # A platform that holds still (measurement noise only) renews nothing.
    renewed = est[3 * n, estimates.RENEWALS]
    rng = np.random.default_rng(1)
    for _ in range(200):
        pose = np.asarray(solver.solve(lengths[-1] + rng.normal(0.0, 1e-6, n)).pose)
        estimates.serving_pinv(legs, pose, arrays.cols, arrays.jac, _have_cols(arrays), est,
                               work)
    assert est[3 * n, estimates.RENEWALS] <= renewed + 1
