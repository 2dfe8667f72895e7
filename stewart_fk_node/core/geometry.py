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
Stewart platform geometry: joint points, home lengths and workspace bounds.

Frames follow the paper's Section II, as docs/design.md states them ("Frames and the paper
preset"): {L} is the base frame, {U} the platform frame, z up. A pose is P = [roll, pitch,
yaw, surge, sway, heave] (rad, rad, rad, m, m, m) of {U} in {L}; at the home pose (all
displacements zero) P = 0.
"""

from __future__ import annotations

from dataclasses import dataclass
import hashlib
import math
from typing import Sequence

import numpy as np

from .arrays import LegValues, Points, Pose, PoseRows

POSE_NAMES = ('roll', 'pitch', 'yaw', 'surge', 'sway', 'heave')
POSE_UNITS = ('rad', 'rad', 'rad', 'm', 'm', 'm')

# The paper's Table 1 in SI (heave 0 ... +0.39 m because our z axis points up).
PAPER_BASE_RADIUS_M = 0.794
PAPER_PLATFORM_RADIUS_M = 0.580
PAPER_HOME_LENGTH_M = 0.719
PAPER_BASE_PAIR_ANGLE_RAD = math.radians(15.0)
PAPER_PLATFORM_PAIR_ANGLE_RAD = math.radians(20.0)
_ANGLE_LIMIT = math.radians(20.1)
PAPER_WORKSPACE_MIN = (-_ANGLE_LIMIT, -_ANGLE_LIMIT, -_ANGLE_LIMIT, -0.236, -0.236, 0.0)
PAPER_WORKSPACE_MAX = (_ANGLE_LIMIT, _ANGLE_LIMIT, _ANGLE_LIMIT, 0.236, 0.236, 0.39)

# Joints closer than this (m) are taken as coincident: two legs on one point make J singular.
_MIN_JOINT_SEPARATION_M = 1e-6
# Slack of the workspace test (m or rad), so that a pose solved exactly on a bound (the paper's
# heave limit 0 is the home pose) is not rejected for the last bits of its residual.
WORKSPACE_SLACK = 1e-9


def _as_array(value, shape_tail: tuple, name: str) -> np.ndarray:
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f'{name}: expected numbers, got {value!r}') from exc
    if shape_tail == (3,) and array.ndim == 1 and array.size % 3 == 0:
        array = array.reshape(-1, 3)  # flat [x1, y1, z1, x2, ...] as in the parameters
    if array.ndim != len(shape_tail) + 1 or array.shape[1:] != shape_tail:
        want = '(n, 3) or a flat list of 3n' if shape_tail == (3,) else '(n,)'
        raise ValueError(f'{name}: expected shape {want}, got {array.shape}')
    if not np.all(np.isfinite(array)):
        raise ValueError(f'{name}: values must be finite')
    return array


@dataclass(frozen=True, eq=False)
class Geometry:
    """
    Joint points, home lengths and workspace of an n-leg (n >= 6) Stewart platform.

    :param base_points: B_i, (n, 3) in the base frame {L}, m.
    :param platform_points: A_i, (n, 3) in the platform frame {U}, m.
    :param home_lengths: L0_i, (n,), the leg lengths at zero actuator displacement, m.
    :param workspace_min: lower pose bounds (rad, rad, rad, m, m, m).
    :param workspace_max: upper pose bounds (rad, rad, rad, m, m, m).
    :raises ValueError: naming the field, for wrong shapes, non-finite values, coincident
        joints, home lengths <= 0 or bounds with min >= max.
    """

    base_points: Points
    platform_points: Points
    home_lengths: LegValues
    workspace_min: Pose
    workspace_max: Pose

    def __post_init__(self) -> None:
        base = _as_array(self.base_points, (3,), 'base_points')
        platform = _as_array(self.platform_points, (3,), 'platform_points')
        home = _as_array(self.home_lengths, (), 'home_lengths')
        n = base.shape[0]
        if n < 6:
            raise ValueError(f'base_points: at least 6 legs are needed, got {n}')
        if platform.shape[0] != n:
            raise ValueError(
                f'platform_points: {platform.shape[0]} points for {n} base points')
        if home.shape[0] != n:
            raise ValueError(f'home_lengths: {home.shape[0]} lengths for {n} legs')
        if np.any(home <= 0.0):
            raise ValueError('home_lengths: every home length must be > 0 m')
        for name, points in (('base_points', base), ('platform_points', platform)):
            gaps = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=-1)
            gaps[np.diag_indices(n)] = np.inf
            if np.min(gaps) < _MIN_JOINT_SEPARATION_M:
                i, j = np.unravel_index(np.argmin(gaps), gaps.shape)
                raise ValueError(f'{name}: joints {i + 1} and {j + 1} coincide')
        lo = _as_array(self.workspace_min, (), 'workspace_min')
        hi = _as_array(self.workspace_max, (), 'workspace_max')
        for name, bound in (('workspace_min', lo), ('workspace_max', hi)):
            if bound.shape != (6,):
                raise ValueError(f'{name}: expected 6 bounds, got {bound.shape[0]}')
        if np.any(lo >= hi):
            axis = POSE_NAMES[int(np.argmax(lo >= hi))]
            raise ValueError(f'workspace_min: must be < workspace_max ({axis})')
        for name, array in (('base_points', base), ('platform_points', platform),
                            ('home_lengths', home), ('workspace_min', lo),
                            ('workspace_max', hi)):
            array.setflags(write=False)
            object.__setattr__(self, name, array)
        # The bounds widened by the slack, as Python floats: numpy indexing of 6 elements
        # costs more than the comparisons (the solvers' own test is in the kernel).
        object.__setattr__(self, '_bounds', tuple(zip(
            (float(v) - WORKSPACE_SLACK for v in lo), (float(v) + WORKSPACE_SLACK for v in hi))))

    @property
    def n_legs(self) -> int:
        """Return the number of legs n."""
        return int(self.home_lengths.shape[0])

    @property
    def workspace_centre(self) -> Pose:
        """Centre of the workspace bounds: the cold-start pose without a network."""
        return 0.5 * (self.workspace_min + self.workspace_max)

    def in_workspace(self, pose: Sequence[float]) -> bool:
        """Whether the pose lies within the bounds (with WORKSPACE_SLACK); False for NaN."""
        for value, (lo, hi) in zip(pose, self._bounds):
            if not lo <= value <= hi:
                return False
        return True

    def fingerprint(self) -> str:
        """
        Short hash of points, home lengths and bounds (rounded to 1 nm / 1 nrad).

        An initial-guess model records the fingerprint of the geometry it was trained for.
        """
        digest = hashlib.sha256()
        for array in (self.base_points, self.platform_points, self.home_lengths,
                      self.workspace_min, self.workspace_max):
            digest.update(np.round(np.asarray(array, dtype=float), 9).tobytes())
        return digest.hexdigest()[:16]

    def random_poses(self, count: int, rng: np.random.Generator) -> PoseRows:
        """Poses drawn uniformly from the workspace box, (count, 6)."""
        return rng.uniform(self.workspace_min, self.workspace_max, size=(count, 6))


def symmetric_geometry(
    base_radius: float = PAPER_BASE_RADIUS_M,
    platform_radius: float = PAPER_PLATFORM_RADIUS_M,
    base_pair_angle: float = PAPER_BASE_PAIR_ANGLE_RAD,
    platform_pair_angle: float = PAPER_PLATFORM_PAIR_ANGLE_RAD,
    home_length: float = PAPER_HOME_LENGTH_M,
    workspace_min: Sequence[float] = PAPER_WORKSPACE_MIN,
    workspace_max: Sequence[float] = PAPER_WORKSPACE_MAX,
) -> Geometry:
    """
    Six legs in joint pairs (docs/design.md, "Frames and the paper preset").

    Base points at 120 deg * k -+ base_pair_angle / 2, platform points at
    120 deg * k + 60 deg -+ platform_pair_angle / 2; each base point is joined to the nearer
    platform point of the neighbouring pair. The base lies in z = -h0 so that the home pose is
    P = 0.

    :param base_radius: R, m.
    :param platform_radius: r, m.
    :param base_pair_angle: angle between the two base points of a pair, rad.
    :param platform_pair_angle: angle between the two platform points of a pair, rad.
    :param home_length: L0 of every leg, m.
    :raises ValueError: naming the argument when no such platform exists.
    """
    for name, value in (('base_radius', base_radius), ('platform_radius', platform_radius),
                        ('home_length', home_length)):
        if not math.isfinite(value) or value <= 0.0:
            raise ValueError(f'{name}: must be a finite value > 0, got {value!r}')
    for name, value in (('base_pair_angle', base_pair_angle),
                        ('platform_pair_angle', platform_pair_angle)):
        if not math.isfinite(value) or not 0.0 < value < math.radians(120.0):
            raise ValueError(f'{name}: must be in (0, 2 pi / 3) rad, got {value!r}')
    base_angles = []
    platform_angles = []
    for k in range(3):
        centre = math.radians(120.0) * k
        base_angles += [centre - base_pair_angle / 2, centre + base_pair_angle / 2]
        platform_angles += [centre - math.radians(60.0) + platform_pair_angle / 2,
                            centre + math.radians(60.0) - platform_pair_angle / 2]
    base = np.array([[base_radius * math.cos(a), base_radius * math.sin(a), 0.0]
                     for a in base_angles])
    platform = np.array([[platform_radius * math.cos(a), platform_radius * math.sin(a), 0.0]
                         for a in platform_angles])
    horizontal = float(np.linalg.norm(platform[0, :2] - base[0, :2]))
    if home_length <= horizontal:
        raise ValueError(
            f'home_length: {home_length} m cannot span the {horizontal:.4f} m horizontal '
            'distance between the joints')
    base[:, 2] = -math.sqrt(home_length ** 2 - horizontal ** 2)
    return Geometry(base, platform, np.full(6, home_length), workspace_min, workspace_max)


def paper_preset() -> Geometry:
    """Return the default geometry: the paper's Table 1 with the joint-pair layout."""
    return symmetric_geometry()


def perturbed(geometry: Geometry, error_m: float, seed: int = 0) -> Geometry:
    """
    Return ``geometry`` as built off its drawing (the sim's ``true_geometry_error_m``).

    Every joint coordinate and home length is off by a normal error of standard deviation
    ``error_m`` (m), drawn from ``seed``; the workspace bounds stay.
    """
    rng = np.random.default_rng(seed)
    return Geometry(geometry.base_points + rng.normal(0.0, error_m, geometry.base_points.shape),
                    geometry.platform_points
                    + rng.normal(0.0, error_m, geometry.platform_points.shape),
                    geometry.home_lengths + rng.normal(0.0, error_m, geometry.n_legs),
                    geometry.workspace_min, geometry.workspace_max)
