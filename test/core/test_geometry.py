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

"""Geometry: the paper preset, the symmetric layout, explicit points and their validation."""

import math

import numpy as np
import pytest
from stewart_fk_node.core import inverse_kinematics, paper_preset, solve_once, symmetric_geometry
from stewart_fk_node.core.geometry import Geometry, PAPER_WORKSPACE_MAX, PAPER_WORKSPACE_MIN


def _angles_deg(points):
    return np.degrees(np.arctan2(points[:, 1], points[:, 0])) % 360.0


def test_paper_preset_layout_matches_interface():
    geometry = paper_preset()
    np.testing.assert_allclose(_angles_deg(geometry.base_points),
                               np.array([-7.5, 7.5, 112.5, 127.5, 232.5, 247.5]) % 360,
                               atol=1e-9)
    np.testing.assert_allclose(_angles_deg(geometry.platform_points),
                               np.array([-50, 50, 70, 170, 190, 290]) % 360, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(geometry.base_points[:, :2], axis=1), 0.794)
    np.testing.assert_allclose(np.linalg.norm(geometry.platform_points[:, :2], axis=1), 0.580)
    np.testing.assert_allclose(geometry.home_lengths, 0.719)
    np.testing.assert_allclose(geometry.workspace_min[:3], -math.radians(20.1))
    np.testing.assert_allclose(geometry.workspace_max[3:], [0.236, 0.236, 0.39])


def test_home_pose_is_zero_displacement():
    np.testing.assert_allclose(inverse_kinematics(paper_preset(), np.zeros(6)), 0.0, atol=1e-15)


def test_start_displacement_gives_paper_heave():
    # INTERFACE check: 0.1702 m on every leg puts the platform at heave ~0.231 m.
    result = solve_once(paper_preset(), np.full(6, 0.1702))
    assert result.success
    np.testing.assert_allclose(result.pose, [0, 0, 0, 0, 0, 0.231], atol=1e-3)


def test_fingerprint_changes_with_geometry():
    a = paper_preset()
    b = symmetric_geometry(home_length=0.72)
    assert a.fingerprint() == paper_preset().fingerprint()
    assert a.fingerprint() != b.fingerprint()


def test_flat_point_lists_accepted():
    g = paper_preset()
    flat = Geometry(g.base_points.ravel().tolist(), g.platform_points.ravel().tolist(),
                    g.home_lengths, PAPER_WORKSPACE_MIN, PAPER_WORKSPACE_MAX)
    np.testing.assert_array_equal(flat.base_points, g.base_points)


def _fields():
    g = paper_preset()
    return {'base_points': g.base_points.copy(), 'platform_points': g.platform_points.copy(),
            'home_lengths': g.home_lengths.copy(),
            'workspace_min': np.array(PAPER_WORKSPACE_MIN),
            'workspace_max': np.array(PAPER_WORKSPACE_MAX)}


def _coincident(fields):
    fields['platform_points'][1] = fields['platform_points'][0]
    return fields


def _nan(fields):
    fields['base_points'][2, 1] = np.nan
    return fields


@pytest.mark.parametrize('change, field', [
    (lambda f: {**f, 'base_points': f['base_points'][:, :2]}, 'base_points'),
    (lambda f: {**f, 'platform_points': f['platform_points'][:5]}, 'platform_points'),
    (lambda f: {**f, 'home_lengths': f['home_lengths'][:5]}, 'home_lengths'),
    (lambda f: {**f, 'base_points': f['base_points'][:5], 'platform_points':
                f['platform_points'][:5], 'home_lengths': f['home_lengths'][:5]},
     'base_points'),
    (_nan, 'base_points'),
    (_coincident, 'platform_points'),
    (lambda f: {**f, 'home_lengths': np.r_[f['home_lengths'][:5], 0.0]}, 'home_lengths'),
    (lambda f: {**f, 'workspace_min': f['workspace_max']}, 'workspace_min'),
    (lambda f: {**f, 'workspace_max': f['workspace_max'][:5]}, 'workspace_max'),
    (lambda f: {**f, 'home_lengths': 'long'}, 'home_lengths'),
])
def test_invalid_geometry_names_the_field(change, field):
    with pytest.raises(ValueError, match=field):
        Geometry(**change(_fields()))


@pytest.mark.parametrize('kwargs, field', [
    ({'base_radius': -1.0}, 'base_radius'),
    ({'platform_radius': float('nan')}, 'platform_radius'),
    ({'home_length': 0.1}, 'home_length'),
    ({'base_pair_angle': 0.0}, 'base_pair_angle'),
    ({'platform_pair_angle': 3.0}, 'platform_pair_angle'),
])
def test_invalid_symmetric_layout_names_the_argument(kwargs, field):
    with pytest.raises(ValueError, match=field):
        symmetric_geometry(**kwargs)


def test_geometry_arrays_are_read_only():
    g = paper_preset()
    with pytest.raises(ValueError):
        g.base_points[0, 0] = 1.0
