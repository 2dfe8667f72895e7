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
What a calibration is worth, and where it goes: the held-out check, the report, the file.

The held-out pairs are solved by the node's own solver (:class:`FKSolver`) from their leg
values, once with the nominal geometry and once with the calibrated one, and each pose is held
against the measured one (for the calibrated geometry through the fitted frames).
"""

from __future__ import annotations

from typing import Any, Dict, List, Sequence

import numpy as np

from .calibration_fit import CalibrationModel, Fit
from .compare import pose_errors
from ..core import FKSolver, Geometry, solve_once
from ..core.transforms import rpy_to_quaternion


def _pose7(pose: Sequence[float]) -> list:
    """Return x, y, z, qx, qy, qz, qw of a (roll, pitch, yaw, x, y, z) pose."""
    return [*pose[3:], *rpy_to_quaternion(*pose[:3])]


def fk_errors(geometry: Geometry, values: np.ndarray, measured: np.ndarray,
              length_mode: str, tolerance_m: float) -> np.ndarray:
    """
    Return (position error m, angle error rad) per row of the FK of ``values`` on ``geometry``.

    :param measured: (m, 6) the measured {U} in {L} to compare with, as the replay's
        comparison does (:func:`compare.pose_errors`). A row the solver does not solve has
        infinite errors.
    :param tolerance_m: the solver's tolerance (``solver.tolerance``, or what the data allow).
    """
    solver = FKSolver(geometry, tolerance_m=tolerance_m, max_iterations=50)
    offset = geometry.home_lengths if length_mode == 'length' else 0.0
    results = [solver.solve(row - offset) for row in values]
    solved = np.array([r.success for r in results], dtype=bool)
    errors = np.full((len(values), 2), np.inf)
    if solved.any():
        errors[solved] = np.column_stack(pose_errors(
            np.array([_pose7(r.pose) for r in results if r.success]),
            np.array([_pose7(pose) for pose in measured[solved]])))
    return errors


def summary(errors: np.ndarray) -> Dict[str, Any]:
    """
    Return the report's error statistics of (position, angle) rows, over the solved ones.

    ``unsolved`` counts the rows the solver did not solve: with more than six legs, lengths
    that no pose of the geometry explains within the tolerance (a redundant platform off its
    drawing). The statistics are None when none was solved.
    """
    solved = np.isfinite(errors[:, 0])
    position, angle = errors[solved, 0], errors[solved, 1]
    if not solved.any():
        return {'unsolved': int(errors.shape[0]), 'rms_position_m': None,
                'p95_position_m': None, 'max_position_m': None, 'rms_angle_rad': None,
                'max_angle_rad': None}
    return {'unsolved': int(np.count_nonzero(~solved)),
            'rms_position_m': float(np.sqrt(np.mean(position ** 2))),
            'p95_position_m': float(np.percentile(position, 95)),
            'max_position_m': float(np.max(position)),
            'rms_angle_rad': float(np.sqrt(np.mean(angle ** 2))),
            'max_angle_rad': float(np.max(angle))}


def held_out_errors(model: CalibrationModel, result: Fit, poses: np.ndarray,
                    values: np.ndarray, tolerance_m: float) -> Dict[str, np.ndarray]:
    """
    Return the held-out pairs' errors with the nominal and with the calibrated geometry.

    With more than six legs no pose matches noisy lengths exactly: the solver's tolerance is
    then at least ten times the fit's RMS residual, what the data support.
    """
    if model.nominal.n_legs > 6:
        tolerance_m = max(tolerance_m, 10.0 * result.rms_residual_m)
    return {'before': fk_errors(model.nominal, values, poses, model.length_mode, tolerance_m),
            'after': fk_errors(model.geometry(result.params), values,
                               model.platform_pose_rows(result.params, poses),
                               model.length_mode, tolerance_m)}


def parameters_table(model: CalibrationModel, result: Fit) -> List[Dict[str, Any]]:
    """Return each reported parameter: name, nominal, fitted and standard error."""
    nominal = np.concatenate([model.nominal.base_points.ravel(),
                              model.nominal.platform_points.ravel(),
                              model.nominal.home_lengths if model.fits_home else [],
                              np.zeros(12 if model.fit_frames else 0)])  # frames: identity
    return [{'name': name, 'nominal': float(v), 'fitted': float(v + d),
             'standard_error': float(e)}
            for name, v, d, e in zip(model.names(), nominal, result.corrections,
                                     result.standard_errors)]


def with_home_inside(geometry: Geometry) -> Geometry:
    """
    Return ``geometry`` with its workspace bounds widened just enough to hold its home pose.

    A platform built off its drawing rests a little elsewhere: with its home pose on a bound
    (the paper's heave 0), the calibrated one may lie outside it, and the node would publish
    no pose at rest. Unchanged when the home pose is inside or does not solve.
    """
    wide = Geometry(geometry.base_points, geometry.platform_points, geometry.home_lengths,
                    geometry.workspace_min - 1.0, geometry.workspace_max + 1.0)
    home = solve_once(wide, np.zeros(geometry.n_legs), start_pose=geometry.workspace_centre)
    if not home.success or geometry.in_workspace(home.pose):
        return geometry
    pose = np.array(home.pose)
    return Geometry(geometry.base_points, geometry.platform_points, geometry.home_lengths,
                    np.minimum(geometry.workspace_min, pose),
                    np.maximum(geometry.workspace_max, pose))


def calibrated_yaml(path: str, node_name: str, geometry: Geometry, header: str,
                    workspace: bool = False) -> str:
    """
    Return the parameters file ``path`` with its geometry replaced by ``geometry``.

    Every other parameter and section stays as written (scalars keep their text, so rcl types
    them as before); in the sections that apply to ``node_name`` every ``geometry.*`` name
    (and with ``workspace`` every ``workspace.*`` one) is removed, and the explicit points,
    home lengths (and bounds) go into the last of them.
    """
    import yaml
    from ..params.file import section_applies
    with open(path, encoding='utf-8') as handle:
        document = yaml.compose(handle, Loader=yaml.SafeLoader)
    applied = [params for key, body in document.value
               if section_applies(key.value, node_name)
               for name, params in body.value if name.value == 'ros__parameters']
    replaced = ('geometry', 'workspace') if workspace else ('geometry',)
    for params in applied:
        params.value = [(k, v) for k, v in params.value
                        if k.value.split('.')[0] not in replaced]
    values = {'geometry.base_points': geometry.base_points.ravel(),
              'geometry.platform_points': geometry.platform_points.ravel(),
              'geometry.home_lengths': geometry.home_lengths}
    if workspace:
        values.update({'workspace.min': geometry.workspace_min,
                       'workspace.max': geometry.workspace_max})
    for name, numbers in values.items():
        items = [yaml.ScalarNode('tag:yaml.org,2002:float', f'{v:.9f}') for v in numbers]
        applied[-1].value.append((yaml.ScalarNode('tag:yaml.org,2002:str', name),
                                  yaml.SequenceNode('tag:yaml.org,2002:seq', items,
                                                    flow_style=True)))
    return header + yaml.serialize(document, width=96)


def plot(errors: Dict[str, np.ndarray], path: str) -> None:
    """Draw the held-out position and angle errors before and after, as histograms."""
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot
    figure, axes = pyplot.subplots(1, 2, figsize=(10, 4))
    for column, (label, scale, unit) in enumerate((('position', 1e3, 'mm'),
                                                   ('angle', np.degrees(1.0), 'deg'))):
        for key in ('before', 'after'):
            finite = errors[key][:, column][np.isfinite(errors[key][:, column])] * scale
            axes[column].hist(finite, bins=40, alpha=0.6, label=f'{key} calibration')
        axes[column].set_xlabel(f'held-out {label} error ({unit})')
        axes[column].set_ylabel('poses')
        axes[column].legend()
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    pyplot.close(figure)
