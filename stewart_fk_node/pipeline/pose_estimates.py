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


"""What the node estimates beside the pose: its covariance and the platform's twist."""

from __future__ import annotations

from typing import Any, Mapping, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from ..core import Geometry, Residual
from ..core.estimates import NO_STAMP, track_arrays, track_interval, track_push, TRACKED
from ..core.uncertainty import (length_variances, pose_covariance, sensitivity,
                                twist_from_poses, twist_from_rates)

# Twist sources.
TWIST_FROM_VELOCITY = 'velocity'
TWIST_FROM_POSES = 'poses'


class Twist(NamedTuple):
    """The platform's twist in the base axes: linear (m/s), angular (rad/s), its source."""

    linear: np.ndarray
    angular: np.ndarray
    source: str


class PoseEstimates:
    """
    The covariance and the twist of solved poses, and the track of the last two.

    :param geometry: the platform.
    :param values: the parameters (``input.length_stddev``).
    :ivar track: the last two solved poses (2, 6), and :attr:`track_stamps` their stamps:
        arrays the compiled cycle pushes onto too.
    :raises ValueError: naming ``input.length_stddev``.
    """

    def __init__(self, geometry: Geometry, values: Mapping[str, Any]) -> None:
        try:
            self.variances_m2 = length_variances(values['input.length_stddev'],
                                                 geometry.n_legs)
        except ValueError as exc:
            raise ValueError(str(exc).replace('stddev_m', 'input.length_stddev')) from None
        self._residual = Residual(geometry)
        self.track, self.track_stamps = track_arrays()

    def push(self, pose: Sequence[float], stamp_ns: Optional[int]) -> None:
        """Track a solved pose and its stamp (None: unknown)."""
        track_push(self.track, self.track_stamps, np.asarray(pose, dtype=float),
                   NO_STAMP if stamp_ns is None else stamp_ns)

    def drop(self) -> None:
        """Forget the track: the next twist needs two new poses."""
        self.track_stamps[TRACKED] = 0

    def sensitivity(self, pose: Sequence[float]) -> Tuple[np.ndarray, float]:
        """Return J+ at ``pose`` (6, n) and the 2-norm condition number of J (eq. 8)."""
        return sensitivity(self._residual.jacobian_rows(pose))

    def covariance(self, pose: Sequence[float], pinv: np.ndarray) -> np.ndarray:
        """Pose covariance, ROS order (x, y, z, rot X, rot Y, rot Z), from the leg noise."""
        return pose_covariance(pinv, pose, self.variances_m2)

    def twist(self, pose: Sequence[float], rates: Optional[Sequence[float]],
              pinv: Optional[np.ndarray] = None) -> Optional[Twist]:
        """
        Return the twist at the solved ``pose`` (the last one pushed), or None.

        From the legs' rates (m/s, leg order: P_dot = J+ L_dot) when given, else from this
        pose and the previous one over their stamps; None after a cold start or when the
        stamps do not increase.

        :param pinv: J+ at the pose when already computed.
        """
        if rates is not None:
            if pinv is None:
                pinv = self.sensitivity(pose)[0]
            return Twist(*twist_from_rates(pinv, pose, rates), TWIST_FROM_VELOCITY)
        found = twist_from_poses(self.track[0], pose, track_interval(self.track_stamps))
        if found is None:
            return None
        return Twist(found[0], found[1], TWIST_FROM_POSES)
