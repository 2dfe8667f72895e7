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
The platform's geometry fitted to measured poses: the model, the fit, its identifiability.

The data are pairs of a measured pose and the leg values at its stamp. Through inverse
kinematics each pose predicts every leg: ``|R A_i + Q - B_i| - L0_i`` (displacement input) or
``|R A_i + Q - B_i|`` (length input, where L0 does not enter), and the fit moves the base
points B_i (m, {L}), the platform points A_i (m, {U}) and the home lengths L0_i (m) until the
predictions match the measured values in the least-squares sense
(``scipy.optimize.least_squares``; Levenberg-Marquardt, or a trust region with a robust loss).

With ``fit_frames`` the measured pose is the marker's frame {M} in the tracker's frame {T}:
the platform is ``X_LT M X_UM^-1``, with X_LT ({T} in {L}) and X_UM ({M} in {U}) fitted too
(each a rotation vector, rad, then a translation, m). Moving {L} or {U} is then absorbed by a
frame and the points alike, so the gauge is fixed: the corrections of the base points, and
those of the platform points, keep their centroid and add no net rotation about it, so the
calibrated points define the nominal frames (docs/design.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np

from ..core import Geometry
from ..core.kinematics import rotation_matrix

_AXES = ('x', 'y', 'z')
_FRAME_FIELDS = ('rx', 'ry', 'rz', 'x', 'y', 'z')
# A combination whose singular value is below this share of the largest cannot be told apart.
RELATIVE_SINGULAR = 1e-6
# Poses closer than this (m, rad on every axis) count as one when counting distinct poses.
DISTINCT_POSE = 1e-3
# The fit's budget: residual evaluations (the Jacobian's apart) per parameter; a well-posed
# fit takes under ten.
EVALUATIONS_PER_PARAMETER = 50


def distinct_poses(poses: np.ndarray) -> int:
    """Return how many of ``poses`` (m, 6) differ by more than :data:`DISTINCT_POSE`."""
    return len(np.unique(np.round(poses / DISTINCT_POSE), axis=0))


def rotation_of_vector(vector: np.ndarray) -> np.ndarray:
    """Return the rotation matrix of a rotation vector (rad; Rodrigues' formula)."""
    angle = float(np.linalg.norm(vector))
    if angle < 1e-15:
        return np.eye(3)
    k = vector / angle
    skew = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * skew + (1.0 - np.cos(angle)) * skew @ skew


def _gauge_basis(points: np.ndarray) -> np.ndarray:
    """Return an orthonormal basis (3n, 3n - 6) of corrections keeping centroid and heading."""
    centred = points - points.mean(axis=0)
    rows = []
    for axis in range(3):
        shift = np.zeros_like(points)
        shift[:, axis] = 1.0
        rows.append(shift.ravel())
        turn = np.cross(np.eye(3)[axis], centred)  # a small rotation about the centroid
        rows.append(turn.ravel())
    _, _, vt = np.linalg.svd(np.array(rows))
    return vt[6:].T


@dataclass(frozen=True)
class CalibrationModel:
    """
    The fitted parameters of a platform and how they map onto its geometry.

    :ivar nominal: the drawing's geometry (the parameters are its corrections).
    :ivar length_mode: 'displacement' (L0 fitted) or 'length' (L0 does not enter).
    :ivar fit_frames: also fit the tracker's frame in {L} and the marker's frame in {U}.
    """

    nominal: Geometry
    length_mode: str = 'displacement'
    fit_frames: bool = False

    @property
    def fits_home(self) -> bool:
        """Whether the home lengths enter the measured values (displacement input)."""
        return self.length_mode == 'displacement'

    def _bases(self) -> Tuple[Optional[np.ndarray], Optional[np.ndarray]]:
        if not self.fit_frames:
            return None, None
        return _gauge_basis(self.nominal.base_points), _gauge_basis(self.nominal.platform_points)

    @property
    def size(self) -> int:
        """Return how many parameters are fitted."""
        n = self.nominal.n_legs
        points = 6 * n - (12 if self.fit_frames else 0)
        return points + (n if self.fits_home else 0) + (12 if self.fit_frames else 0)

    def names(self) -> List[str]:
        """Return the reported parameters' names: every coordinate, leg zero and frame field."""
        n = self.nominal.n_legs
        names = [f'base_point_{i + 1}.{a}' for i in range(n) for a in _AXES]
        names += [f'platform_point_{i + 1}.{a}' for i in range(n) for a in _AXES]
        if self.fits_home:
            names += [f'home_length_{i + 1}' for i in range(n)]
        if self.fit_frames:
            names += [f'tracker_in_base.{f}' for f in _FRAME_FIELDS]
            names += [f'marker_in_platform.{f}' for f in _FRAME_FIELDS]
        return names

    def expand(self, params: np.ndarray) -> np.ndarray:
        """Return the reported parameters' corrections (see :meth:`names`) of ``params``."""
        n = self.nominal.n_legs
        base, platform = self._bases()
        at = 0
        parts = []
        for basis in (base, platform):
            width = 3 * n if basis is None else basis.shape[1]
            chunk = params[at:at + width]
            parts.append(chunk if basis is None else basis @ chunk)
            at += width
        parts.append(params[at:])  # home lengths and frames as they are
        return np.concatenate(parts)

    def jacobian_of_expand(self) -> np.ndarray:
        """Return d(expand)/d(params): linear, so the covariance maps through it."""
        return np.column_stack([self.expand(e) for e in np.eye(self.size)])

    def geometry(self, params: np.ndarray) -> Geometry:
        """Return the calibrated geometry of ``params`` (the nominal workspace kept)."""
        n = self.nominal.n_legs
        full = self.expand(params)
        base = self.nominal.base_points + full[:3 * n].reshape(n, 3)
        platform = self.nominal.platform_points + full[3 * n:6 * n].reshape(n, 3)
        home = self.nominal.home_lengths.copy()
        if self.fits_home:
            home = home + full[6 * n:7 * n]
        return Geometry(base, platform, home, self.nominal.workspace_min,
                        self.nominal.workspace_max)

    def frames(self, params: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Return X_LT and X_UM (4x4) of ``params`` (identities without ``fit_frames``)."""
        if not self.fit_frames:
            return np.eye(4), np.eye(4)
        tail = params[-12:]
        out = []
        for field in (tail[:6], tail[6:]):
            frame = np.eye(4)
            frame[:3, :3] = rotation_of_vector(field[:3])
            frame[:3, 3] = field[3:]
            out.append(frame)
        return out[0], out[1]

    def platform_poses(self, params: np.ndarray, measured: np.ndarray
                       ) -> Tuple[np.ndarray, np.ndarray]:
        """Return (R (m, 3, 3), Q (m, 3)) of {U} in {L} for measured poses (m, 6)."""
        rotations = rotation_matrix(measured[:, :3])
        origins = measured[:, 3:]
        if not self.fit_frames:
            return rotations, origins
        tracker, marker = self.frames(params)
        inverse = np.linalg.inv(marker)
        r = tracker[:3, :3] @ rotations @ inverse[:3, :3]
        q = (tracker[:3, :3] @ (rotations @ inverse[:3, 3] + origins).T).T + tracker[:3, 3]
        return r, q

    def platform_pose_rows(self, params: np.ndarray, measured: np.ndarray) -> np.ndarray:
        """Return {U} in {L} for measured poses (m, 6) as (roll, pitch, yaw, x, y, z) rows."""
        r, q = self.platform_poses(params, measured)
        rpy = np.column_stack([np.arctan2(r[:, 2, 1], r[:, 2, 2]),  # R = Rz Ry Rx, eq. (2)
                               np.arcsin(np.clip(-r[:, 2, 0], -1.0, 1.0)),
                               np.arctan2(r[:, 1, 0], r[:, 0, 0])])
        return np.concatenate([rpy, q], axis=1)

    def predicted(self, params: np.ndarray, measured: np.ndarray) -> np.ndarray:
        """Return the leg values (m, n) the measured poses predict with ``params``."""
        geometry = self.geometry(params)
        r, q = self.platform_poses(params, measured)
        legs = np.einsum('mij,nj->mni', r, geometry.platform_points) + q[:, None, :] \
            - geometry.base_points[None, :, :]
        lengths = np.linalg.norm(legs, axis=2)
        return lengths - geometry.home_lengths if self.fits_home else lengths


@dataclass(frozen=True)
class Fit:
    """
    A finished fit: the parameters, their uncertainty and what the data could not tell.

    :ivar params: the fitted parameter vector (:class:`CalibrationModel`'s).
    :ivar corrections: the reported parameters' change from nominal (m, rad).
    :ivar standard_errors: their standard errors, from the residuals' variance.
    :ivar singular_values: of the residuals' Jacobian, largest first.
    :ivar condition_number: the largest singular value over the smallest.
    :ivar unidentifiable: each combination of parameters the data cannot tell apart, as text.
    :ivar rms_residual_m: RMS of the leg residuals at the fit.
    :ivar status: scipy's status (0: the evaluation budget ran out) and its message.
    """

    params: np.ndarray
    corrections: np.ndarray
    standard_errors: np.ndarray
    singular_values: np.ndarray
    condition_number: float
    unidentifiable: List[str]
    rms_residual_m: float
    status: Tuple[int, str]


def fit(model: CalibrationModel, measured: np.ndarray, values: np.ndarray,
        loss: str = 'linear') -> Fit:
    """
    Fit ``model`` to measured poses (m, 6) and the leg values at their stamps (m, n).

    :param loss: scipy's loss: 'linear' (Levenberg-Marquardt), or a robust one ('soft_l1',
        'huber', 'cauchy') solved by a trust region.
    """
    from scipy.optimize import least_squares

    def residuals(params):
        return (model.predicted(params, measured) - values).ravel()

    start = np.zeros(model.size)
    # What the data cannot tell apart at the drawing, they cannot at the fit either (the
    # corrections are small): a rank-deficient problem is named, not iterated to its budget.
    names = model.names()
    expand = model.jacobian_of_expand()
    unseen = _unidentifiable(_jacobian(residuals, start), expand, names)
    if unseen:
        return Fit(start, model.expand(start), np.full(len(names), np.inf), np.zeros(0),
                   float('inf'), unseen, float(np.sqrt(np.mean(residuals(start) ** 2))),
                   (-1, 'not fitted: the data cannot tell parameters apart'))
    result = least_squares(residuals, start, jac=lambda params: _jacobian(residuals, params),
                           method='lm' if loss == 'linear' else 'trf', loss=loss,
                           x_scale=1e-3, xtol=1e-10, ftol=1e-10,
                           max_nfev=EVALUATIONS_PER_PARAMETER * (model.size + 1))
    _, s, vt = np.linalg.svd(result.jac, full_matrices=False)
    dof = max(result.fun.size - model.size, 1)
    variance = float(result.fun @ result.fun) / dof
    small = s < RELATIVE_SINGULAR * s[0]
    inverse = np.where(small, 0.0, 1.0 / np.where(small, 1.0, s) ** 2)
    covariance = (vt.T * inverse) @ vt * variance
    reported = expand @ covariance @ expand.T
    return Fit(result.x, model.expand(result.x), np.sqrt(np.clip(np.diag(reported), 0, None)),
               s, float(s[0] / s[-1]) if s[-1] > 0 else float('inf'),
               [_combination(names, expand @ vt[k]) for k in np.flatnonzero(small)],
               float(np.sqrt(np.mean(result.fun ** 2))), (result.status, result.message))


def _jacobian(residuals, at: np.ndarray, step: float = 1e-6) -> np.ndarray:
    """
    Return the central-difference Jacobian of ``residuals`` at ``at`` (steps in m or rad).

    Central, with a fixed step: scipy's own forward differences scale their step with the
    parameters, which start at 0 here, and left older scipy (noble's 1.11) stalled near
    5e-9 m of residual on exact data.
    """
    columns = []
    for k in range(at.size):
        ahead, behind = at.copy(), at.copy()
        ahead[k] += step
        behind[k] -= step
        columns.append((residuals(ahead) - residuals(behind)) / (2.0 * step))
    return np.column_stack(columns)


def _unidentifiable(jac: np.ndarray, expand: np.ndarray, names: List[str]) -> List[str]:
    """Name each direction of the parameters that ``jac`` hardly sees."""
    _, s, vt = np.linalg.svd(jac, full_matrices=False)
    return [_combination(names, expand @ vt[k])
            for k in np.flatnonzero(s < RELATIVE_SINGULAR * s[0])]


def _combination(names: List[str], direction: np.ndarray) -> str:
    """Name a direction in parameter space by its largest components ('0.71 a - 0.71 b')."""
    direction = direction / np.max(np.abs(direction))
    order = np.argsort(-np.abs(direction))
    terms = [f'{direction[k]:+.2f} {names[k]}' for k in order[:4]
             if abs(direction[k]) >= 0.25]
    return ' '.join(terms).lstrip('+')
