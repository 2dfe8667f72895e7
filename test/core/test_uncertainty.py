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

"""Covariance, twist and conditioning from the Jacobian at the solved pose."""

import numpy as np
import pytest
from stewart_fk_node.core import (estimates, FKSolver, inverse_kinematics, kernel,
                                  paper_preset, rotation_matrix)
from stewart_fk_node.core.uncertainty import (length_variances, pose_covariance,
                                              pose_sensitivity, twist_from_poses,
                                              twist_from_rates)

GEOMETRY = paper_preset()
POSE = np.array([0.15, -0.1, 0.2, 0.05, -0.08, 0.25])


def _rotation_vector(rot):
    angle = np.arccos(np.clip(0.5 * (np.trace(rot) - 1.0), -1.0, 1.0))
    skew = 0.5 * np.array([rot[2, 1] - rot[1, 2], rot[0, 2] - rot[2, 0], rot[1, 0] - rot[0, 1]])
    return skew * (angle / np.sin(angle)) if angle > 1e-12 else skew


def _compiled_covariance(variances):
    """Return the covariance as the node's compiled cycle computes it (core.estimates)."""
    n = GEOMETRY.n_legs
    est = estimates.estimate_array(n)
    legs = kernel.leg_table(GEOMETRY.platform_points, GEOMETRY.base_points,
                            GEOMETRY.home_lengths)
    empty = np.zeros((n, 6))
    assert estimates.serving_pinv(legs, POSE, empty, empty, False, est,
                                  np.zeros((6, 6 + n))) == estimates.OWN_C
    out = np.zeros(36)
    estimates.covariance(est[n:2 * n], POSE, variances, np.zeros((6, 6 + n)), out)
    return out.reshape(6, 6)


@pytest.mark.parametrize('implementation', ['numpy', 'compiled'])
def test_covariance_matches_monte_carlo_spread_of_solutions(implementation):
    sigma = np.array([2e-4, 1e-4, 3e-4, 1e-4, 2e-4, 1e-4])
    variances = length_variances(sigma, 6)
    if implementation == 'numpy':
        expected = pose_covariance(pose_sensitivity(GEOMETRY, POSE)[0], POSE, variances)
    else:
        expected = _compiled_covariance(variances)
    rng = np.random.default_rng(3)
    exact = inverse_kinematics(GEOMETRY, POSE)
    solver = FKSolver(GEOMETRY, tolerance_m=1e-12, max_iterations=50)
    samples = []
    for _ in range(4000):
        result = solver.solve(exact + rng.normal(0.0, sigma))
        assert result.success
        pose = np.asarray(result.pose)
        # ROS order: position, then the rotation about the fixed base axes
        rot = rotation_matrix(pose[:3]) @ rotation_matrix(POSE[:3]).T
        samples.append(np.r_[pose[3:] - POSE[3:], _rotation_vector(rot)])
    spread = np.cov(np.array(samples).T)
    scale = np.sqrt(np.outer(np.diag(expected), np.diag(expected)))
    np.testing.assert_allclose(spread / scale, expected / scale, atol=0.08)
    np.testing.assert_allclose(np.diag(spread), np.diag(expected), rtol=0.1)


def test_covariance_is_symmetric_positive_definite():
    sens, _ = pose_sensitivity(GEOMETRY, POSE)
    cov = pose_covariance(sens, POSE, length_variances([1e-5], 6))
    np.testing.assert_allclose(cov, cov.T, atol=1e-24)
    assert np.all(np.linalg.eigvalsh(cov) > 0)


def test_twist_from_rates_matches_finite_differences():
    rng = np.random.default_rng(4)
    p_dot = rng.normal(0, 0.1, 6)
    h = 1e-6
    rates = (inverse_kinematics(GEOMETRY, POSE + h * p_dot)
             - inverse_kinematics(GEOMETRY, POSE - h * p_dot)) / (2 * h)
    sens, _ = pose_sensitivity(GEOMETRY, POSE)
    linear, angular = twist_from_rates(sens, POSE, rates)
    np.testing.assert_allclose(linear, p_dot[3:], atol=1e-8)
    rot_dot = (rotation_matrix(POSE[:3] + h * p_dot[:3])
               - rotation_matrix(POSE[:3] - h * p_dot[:3])) / (2 * h)
    omega_hat = rot_dot @ rotation_matrix(POSE[:3]).T
    omega = np.array([omega_hat[2, 1], omega_hat[0, 2], omega_hat[1, 0]])
    np.testing.assert_allclose(angular, omega, atol=1e-8)


def test_twist_from_poses_agrees_with_rates():
    rng = np.random.default_rng(5)
    p_dot = rng.normal(0, 0.1, 6)
    dt = 1e-4
    linear, angular = twist_from_poses(POSE, POSE + dt * p_dot, dt)
    sens, _ = pose_sensitivity(GEOMETRY, POSE)
    rates = (inverse_kinematics(GEOMETRY, POSE + 1e-7 * p_dot)
             - inverse_kinematics(GEOMETRY, POSE - 1e-7 * p_dot)) / 2e-7
    lin_r, ang_r = twist_from_rates(sens, POSE, rates)
    np.testing.assert_allclose(linear, lin_r, atol=1e-6)
    np.testing.assert_allclose(angular, ang_r, atol=1e-4)
    assert twist_from_poses(POSE, POSE, 0.0) is None
    assert twist_from_poses(POSE, POSE, -1.0) is None


def test_condition_number_grows_towards_a_singularity():
    # Lowering the platform into the base plane (z = -h0) makes every leg horizontal: no leg
    # then senses heave and J is singular.
    h0 = -GEOMETRY.base_points[0, 2]
    conditions = [pose_sensitivity(GEOMETRY, [0, 0, 0, 0, 0, z])[1]
                  for z in (0.0, -0.3, -h0 + 0.01, -h0 + 1e-4)]
    assert conditions == sorted(conditions)
    assert conditions[0] < 10 and conditions[-1] > 1e3
    sens, cond = pose_sensitivity(GEOMETRY, [0, 0, 0, 0, 0, -h0])
    assert cond == float('inf')
    assert np.all(np.isinf(sens))


@pytest.mark.parametrize('value', [[1e-5] * 5, [-1.0], [float('nan')]])
def test_length_variances_validated(value):
    with pytest.raises(ValueError, match='stddev_m'):
        length_variances(value, 6)
