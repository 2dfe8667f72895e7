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
The core's arrays by shape: float64 ndarrays whose type names their axes.

A fixed axis is a ``Literal`` size (6 pose coordinates, 3 coordinates of a point), n the
legs, m the rows of a batch; ``...`` any leading axes (a function of one pose takes many).
For the reader and a type checker: numpy does not check shapes when the code runs, and the
functions keep their ``ValueError`` naming the argument.
"""

from __future__ import annotations

from typing import Any, Literal, Tuple

import numpy as np

_F = np.dtype[np.float64]

# (6,): roll, pitch, yaw (rad), surge, sway, heave (m): {U} in {L}.
Pose = np.ndarray[Tuple[Literal[6]], _F]
# (..., 6): any number of poses.
Poses = np.ndarray[Tuple[Any, ...], _F]
# (m, 6): a batch of poses, one per row.
PoseRows = np.ndarray[Tuple[int, Literal[6]], _F]
# (n,): one value per leg (displacements, lengths or home lengths, m).
LegValues = np.ndarray[Tuple[int], _F]
# (..., n): one value per leg for each of any number of poses.
LegValuesOf = np.ndarray[Tuple[Any, ...], _F]
# (m, n): a batch of per-leg values, one cycle per row.
LegRows = np.ndarray[Tuple[int, int], _F]
# (n, 3): one point per leg (A_i in {U} or B_i in {L}), m.
Points = np.ndarray[Tuple[int, Literal[3]], _F]
# (..., n, 3): points or leg vectors for each of any number of poses, m.
PointsOf = np.ndarray[Tuple[Any, ...], _F]
# (..., 3, 3): rotation matrices R of eq. (2), or E(q).
Rotations = np.ndarray[Tuple[Any, ...], _F]
# (..., n, 6): Jacobians dF/dP of eq. (8), one row per leg.
Jacobians = np.ndarray[Tuple[Any, ...], _F]
# (m,): one number per row of a batch: float64, int64 counts, bool flags.
RowValues = np.ndarray[Tuple[int], _F]
RowCounts = np.ndarray[Tuple[int], np.dtype[np.int64]]
RowFlags = np.ndarray[Tuple[int], np.dtype[np.bool_]]
# (6, n): J+, the pose change per leg change (rad/m and m/m).
Sensitivity = np.ndarray[Tuple[Literal[6], int], _F]
# (6, 6): a pose covariance in the ROS order (x, y, z, rot_X, rot_Y, rot_Z).
Covariance = np.ndarray[Tuple[Literal[6], Literal[6]], _F]
# (3,): a vector in base-frame axes (a linear or an angular velocity).
Vector3 = np.ndarray[Tuple[Literal[3]], _F]
