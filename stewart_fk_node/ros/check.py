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
``stewart_fk_node --check-params FILE``: a parameters file checked as the node reads it, no DDS.

It builds the geometry and the pipeline, loads the initial-guess model, solves the workspace
centre and the home pose, checks the process settings, and prints the resolved parameters.
"""

from __future__ import annotations

from typing import Any, List

import numpy as np

from .threads import check_cpus, realtime_refusal
from ..core import inverse_kinematics
from ..params.file import DEFAULT_NODE_NAME, read_params_file
from ..params.table import defaults, PARAMS, yaml_value
from ..pipeline import FKPipeline


def check_params_file(path: str, node_name: str = DEFAULT_NODE_NAME) -> List[str]:
    """
    Check ``path`` as the node ``node_name`` (fully qualified) would read it.

    :return: the report's lines.
    :raises ValueError: naming the parameter (or the file) that is wrong, or the file's
        sections when none applies to ``node_name``.
    """
    given = read_params_file(path, node_name).require_section()
    values = defaults()
    values.update(given.values)
    pipeline = FKPipeline.from_params(values)
    geometry, guess, note = pipeline.geometry, pipeline.initial_guess, pipeline.guess_note
    values['joint_names'] = pipeline.joint_names
    if values['cpu_affinity']:
        check_cpus(values['cpu_affinity'])
    if values['realtime_priority']:
        refusal = realtime_refusal(values['realtime_priority'])
        if refusal:
            raise ValueError(refusal)
    lines = [f'{path} for {given.node_name} (sections {", ".join(given.applied)}): '
             f'{geometry.n_legs} legs, geometry {geometry.fingerprint()}, '
             f'joints {pipeline.joint_names}, {pipeline.length_mode} input']
    lines.append('initial guess: ' + (f'network {guess.path} ({guess.kind})' if guess else
                                      f'workspace centre ({note})'))
    if guess is not None and guess.reference_note:
        lines.append(f'warning: {guess.reference_note}')
    if guess is not None and guess.reference_info:
        lines.append(guess.reference_info)
    centre = geometry.workspace_centre
    lines.append(_solve('the workspace centre', pipeline, inverse_kinematics(geometry, centre),
                        centre))
    lines.append(_solve('the home pose (all displacements 0)', pipeline,
                        np.zeros(geometry.n_legs), None))
    lines.append('resolved parameters:')
    lines += [f'  {spec.name}: {_shown(values[spec.name])}' for spec in PARAMS]
    lines += [f'  {name}: {_shown(value)} (rclpy)' for name, value in given.passthrough.items()]
    lines += ['warning: ' + warning for warning in given.duplicate_warnings()]
    if given.unknown:
        lines.append('warning: ' + given.unknown_warning())
    return lines


def _shown(value: Any) -> str:
    return yaml_value(list(value) if isinstance(value, (list, tuple)) else value)


def _solve(what: str, pipeline: FKPipeline, displacements: np.ndarray, expected) -> str:
    """Solve one input from a cold start; return the report line or raise ValueError."""
    pipeline.solver.reset()
    positions = displacements + (pipeline.geometry.home_lengths
                                 if pipeline.length_mode == 'length' else 0.0)
    cycle = pipeline.process(pipeline.joint_names, positions.tolist())
    if not cycle.success:
        raise ValueError(f'geometry: {what} does not solve ({cycle.reject or "failed"}: '
                         f'{cycle.message}); check the points, home lengths and workspace')
    pose = np.asarray(cycle.result.pose)
    if expected is not None and not np.allclose(pose, expected, atol=1e-6):
        raise ValueError(f'geometry: {what} solved to {np.round(pose, 6).tolist()}, not '
                         f'{np.round(expected, 6).tolist()}: another assembly mode inside '
                         'the workspace bounds; narrow workspace.min/max')
    return (f'{what}: solved in {cycle.result.iterations} iterations to '
            f'{_pose_text(pose)}')


def _pose_text(pose: np.ndarray) -> str:
    roll, pitch, yaw = np.degrees(pose[:3])
    return (f'roll {roll:.3f} pitch {pitch:.3f} yaw {yaw:.3f} deg, x {pose[3]:.4f} '
            f'y {pose[4]:.4f} z {pose[5]:.4f} m')
