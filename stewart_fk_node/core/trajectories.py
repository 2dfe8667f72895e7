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
Test motions of the paper (and a few more), as displacements and, where known, poses.

Each trajectory maps times (s) to actuator displacements (m) and the true pose (rad, m) when the
motion is defined in pose space. Used by the simulated driver, the benchmarks and the tests.

Every motion stays within the geometry's workspace bounds, for any platform: the paper's
motions (eq. 23, Section IV.B) are defined in its workspace and mapped onto another one axis by
axis, about its centre and scaled to its half-range (the identity on the paper's platform);
the others are fractions of the half-ranges about the centre. :func:`outside_workspace` says
where a motion would leave them all the same (a joint-space motion on an unusual platform).
"""

from __future__ import annotations

import math
from typing import Callable, Dict, Optional, Tuple

import numpy as np

from .geometry import Geometry, PAPER_WORKSPACE_MAX, PAPER_WORKSPACE_MIN
from .kinematics import inverse_kinematics
from .results import outside_of

# The paper's starting displacement of Section IV.B and the heave it gives (0.2304 m).
START_DISPLACEMENT_M = 0.1702
START_HEAVE_M = 0.2304

Sample = Tuple[np.ndarray, Optional[np.ndarray]]

_PAPER_CENTRE = 0.5 * (np.array(PAPER_WORKSPACE_MIN) + np.array(PAPER_WORKSPACE_MAX))
_PAPER_HALF = 0.5 * (np.array(PAPER_WORKSPACE_MAX) - np.array(PAPER_WORKSPACE_MIN))


def _in_paper_workspace(geometry: Geometry) -> bool:
    """Whether ``geometry`` has the paper's workspace bounds (the paper's motions as they are)."""
    return (np.array_equal(geometry.workspace_min, PAPER_WORKSPACE_MIN)
            and np.array_equal(geometry.workspace_max, PAPER_WORKSPACE_MAX))


def _paper_to(geometry: Geometry, poses: np.ndarray) -> np.ndarray:
    """Map poses in the paper's workspace onto ``geometry``'s: same place relative to each."""
    if _in_paper_workspace(geometry):
        return poses  # its numbers exactly
    half = 0.5 * (geometry.workspace_max - geometry.workspace_min)
    return geometry.workspace_centre + (poses - _PAPER_CENTRE) * (half / _PAPER_HALF)


def eq23(geometry: Geometry, times: np.ndarray) -> Sample:
    """
    Eq. (23): roll 4 deg sin(2 pi t), sway 5 cm sin(pi t), at the Section IV.B heave.

    In the paper's workspace; mapped onto another platform's (see the module's doc).
    """
    times = np.asarray(times, dtype=float)
    poses = np.zeros(times.shape + (6,))
    poses[..., 0] = math.radians(4.0) * np.sin(2.0 * math.pi * times)
    poses[..., 4] = 0.05 * np.sin(math.pi * times)
    poses[..., 5] = START_HEAVE_M
    poses = _paper_to(geometry, poses)
    return inverse_kinematics(geometry, poses), poses


def actuators_1_3(geometry: Geometry, times: np.ndarray) -> Sample:
    """
    Section IV.B: all legs at 17.02 cm, legs 1 and 3 add 6 cm sin(2 pi 0.5 t).

    On another platform the legs start from the displacements of the Section IV.B pose
    mapped onto its workspace, and the wave scales with its heave half-range. Defined in
    joint space, so the true pose is not known in closed form (None).
    """
    times = np.asarray(times, dtype=float)
    if _in_paper_workspace(geometry):
        base, amplitude = np.full(geometry.n_legs, START_DISPLACEMENT_M), 0.06
    else:
        base = inverse_kinematics(geometry, _paper_to(
            geometry, np.array([0.0, 0.0, 0.0, 0.0, 0.0, START_HEAVE_M])))
        amplitude = 0.06 * (geometry.workspace_max[5] - geometry.workspace_min[5]) \
            / (2.0 * _PAPER_HALF[5])
    disp = np.broadcast_to(base, times.shape + (geometry.n_legs,)).copy()
    wave = amplitude * np.sin(2.0 * math.pi * 0.5 * times)
    disp[..., 0] += wave
    disp[..., 2] += wave
    return disp, None


def all_axes(geometry: Geometry, times: np.ndarray) -> Sample:
    """Every axis at once: 60 % of each half-range about the workspace centre, 0.2-0.45 Hz."""
    times = np.asarray(times, dtype=float)
    centre = geometry.workspace_centre
    half = 0.5 * (geometry.workspace_max - geometry.workspace_min)
    freqs = np.array([0.31, 0.23, 0.19, 0.27, 0.41, 0.37])
    phases = np.array([0.0, 1.1, 2.3, 0.7, 1.9, 2.9])
    poses = centre + 0.6 * half * np.sin(2.0 * math.pi * freqs * times[..., None] + phases)
    return inverse_kinematics(geometry, poses), poses


def steps(geometry: Geometry, times: np.ndarray) -> Sample:
    """Step every 0.5 s between the centre and four corners at 50 % of the half-range."""
    times = np.asarray(times, dtype=float)
    centre = geometry.workspace_centre
    half = 0.5 * (geometry.workspace_max - geometry.workspace_min)
    corners = np.array([[0, 0, 0, 0, 0, 0], [1, 1, 0, 1, 0, 0], [-1, 0, 1, 0, 1, -1],
                        [0, -1, -1, -1, -1, 1], [1, -1, 1, 0, 0, 1]], dtype=float)
    index = (np.floor(times / 0.5).astype(int)) % len(corners)
    poses = centre + 0.5 * half * corners[index]
    return inverse_kinematics(geometry, poses), poses


TRAJECTORIES: Dict[str, Callable[[Geometry, np.ndarray], Sample]] = {
    'eq23': eq23,
    'actuators_1_3': actuators_1_3,
    'all_axes': all_axes,
    'steps': steps,
}


def outside_workspace(geometry: Geometry, poses: np.ndarray, times: np.ndarray
                      ) -> Optional[str]:
    """
    Say where ``poses`` (..., 6) at ``times`` (s) first leave the workspace bounds, or None.

    A NaN row stands for a pose no solve found.
    """
    for k, pose in enumerate(np.reshape(poses, (-1, 6))):
        if geometry.in_workspace(pose):
            continue
        at = f'at t = {np.ravel(times)[k]:.3f} s'
        if np.isnan(pose).any():
            return f'no pose solves its leg lengths {at}'
        return f'{outside_of(pose, geometry.workspace_min, geometry.workspace_max)} {at}'
    return None


def sample(name: str, geometry: Geometry, times: np.ndarray) -> Sample:
    """
    Displacements (..., n) and poses (..., 6) or None of trajectory ``name`` at ``times``.

    :raises ValueError: naming ``name`` when unknown.
    """
    try:
        function = TRAJECTORIES[name]
    except KeyError:
        raise ValueError(f'trajectory: one of {sorted(TRAJECTORIES)}, got {name!r}') from None
    return function(geometry, times)
