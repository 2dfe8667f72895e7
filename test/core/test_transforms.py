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

"""The orientation conversions of eq. (2), in Python and compiled."""

import numpy as np
from stewart_fk_node.core import kernel
from stewart_fk_node.core.kinematics import rotation_matrix
from stewart_fk_node.core.transforms import quaternion_to_rpy, rpy_to_quaternion

ANGLES = np.random.default_rng(5).uniform([-np.pi, -1.5, -np.pi], [np.pi, 1.5, np.pi], (500, 3))


def _matrix(q):
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def test_quaternion_to_rpy_inverts_rpy_to_quaternion():
    for rpy in ANGLES:
        q = rpy_to_quaternion(*rpy)
        assert np.isclose(np.dot(q, q), 1.0)
        np.testing.assert_allclose(quaternion_to_rpy(*q), rpy, atol=1e-12)


def test_the_quaternion_is_the_rotation_of_eq_2():
    for rpy in ANGLES[:50]:
        np.testing.assert_allclose(_matrix(rpy_to_quaternion(*rpy)), rotation_matrix(rpy),
                                   atol=1e-12)


def test_the_compiled_quaternion_is_the_same_source():
    for rpy in ANGLES[:50]:
        assert kernel.quaternion(*rpy) == rpy_to_quaternion(*rpy)
