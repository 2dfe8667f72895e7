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

"""Inverse kinematics, eq. (3), and the analytic Jacobian, eq. (8)."""

from geometries import irregular, seven_legs
import numpy as np
import pytest
from stewart_fk_node.core import (euler_rate_matrix, inverse_kinematics, jacobian, leg_lengths,
                                  paper_preset, Residual, rotation_matrix)


GEOMETRIES = {'paper': paper_preset, 'irregular': lambda: irregular(3),
              'seven_legs': seven_legs}


def test_rotation_matrix_is_rz_ry_rx():
    rng = np.random.default_rng(1)
    for roll, pitch, yaw in rng.uniform(-1, 1, (20, 3)):
        cx, sx = np.cos(roll), np.sin(roll)
        cy, sy = np.cos(pitch), np.sin(pitch)
        cz, sz = np.cos(yaw), np.sin(yaw)
        rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
        ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
        rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
        np.testing.assert_allclose(rotation_matrix([roll, pitch, yaw]), rz @ ry @ rx,
                                   atol=1e-15)


def test_euler_rate_matrix_matches_rotation_derivative():
    rng = np.random.default_rng(2)
    h = 1e-7
    for rpy in rng.uniform(-0.5, 0.5, (10, 3)):
        rot = rotation_matrix(rpy)
        for k in range(3):
            step = np.zeros(3)
            step[k] = h
            d_rot = (rotation_matrix(rpy + step) - rotation_matrix(rpy - step)) / (2 * h)
            omega_hat = d_rot @ rot.T
            omega = np.array([omega_hat[2, 1], omega_hat[0, 2], omega_hat[1, 0]])
            np.testing.assert_allclose(omega, euler_rate_matrix(rpy)[:, k], atol=1e-8)


@pytest.mark.parametrize('name', sorted(GEOMETRIES))
def test_ik_vectorised_equals_single(name):
    geometry = GEOMETRIES[name]()
    poses = geometry.random_poses(50, np.random.default_rng(3))
    batch = inverse_kinematics(geometry, poses)
    assert batch.shape == (50, geometry.n_legs)
    for pose, row in zip(poses, batch):
        np.testing.assert_allclose(inverse_kinematics(geometry, pose), row, atol=1e-15)
        expected = [np.linalg.norm(rotation_matrix(pose[:3]) @ a + pose[3:] - b) - l0
                    for a, b, l0 in zip(geometry.platform_points, geometry.base_points,
                                        geometry.home_lengths)]
        np.testing.assert_allclose(row, expected, atol=1e-14)
    np.testing.assert_allclose(leg_lengths(geometry, poses), batch + geometry.home_lengths)


@pytest.mark.parametrize('name', sorted(GEOMETRIES))
def test_scalar_residual_matches_numpy_ik(name):
    geometry = GEOMETRIES[name]()
    residual = Residual(geometry)
    rng = np.random.default_rng(4)
    out = [0.0] * geometry.n_legs
    for pose in geometry.random_poses(50, rng):
        measured = rng.uniform(0.0, 0.3, geometry.n_legs)
        worst, total = residual(pose.tolist(), measured.tolist(), out)
        expected = inverse_kinematics(geometry, pose) - measured
        np.testing.assert_allclose(out, expected, atol=1e-14)
        assert worst == pytest.approx(np.max(np.abs(expected)), abs=1e-14)
        assert total == pytest.approx(np.sum(expected ** 2), rel=1e-12)


def test_scalar_residual_never_hides_nan():
    residual = Residual(paper_preset())
    out = [0.0] * 6
    assert residual([np.nan, 0, 0, 0, 0, 0.2], [0.0] * 6, out) == (np.inf, np.inf)
    assert residual([0, 0, 0, 0, 0, 0.2], [0.0] * 5 + [np.nan], out) == (np.inf, np.inf)


@pytest.mark.parametrize('name', sorted(GEOMETRIES))
def test_jacobian_matches_finite_differences(name):
    geometry = GEOMETRIES[name]()
    rng = np.random.default_rng(5)
    h = 1e-6
    poses = geometry.random_poses(30, rng)
    analytic = jacobian(geometry, poses)
    assert analytic.shape == (30, geometry.n_legs, 6)
    for pose, jac in zip(poses, analytic):
        numeric = np.empty_like(jac)
        for k in range(6):
            step = np.zeros(6)
            step[k] = h
            numeric[:, k] = (inverse_kinematics(geometry, pose + step)
                             - inverse_kinematics(geometry, pose - step)) / (2 * h)
        np.testing.assert_allclose(jac, numeric, atol=1e-8)
        rows = Residual(geometry).jacobian_rows(pose.tolist())
        np.testing.assert_allclose(rows, jac, atol=1e-14)


def test_poses_shape_is_checked():
    with pytest.raises(ValueError, match='poses'):
        inverse_kinematics(paper_preset(), np.zeros(5))
    with pytest.raises(ValueError, match='poses'):
        jacobian(paper_preset(), np.zeros((3, 7)))
