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
The parameter table: one list drives declaration, descriptors, validation and the docs.

Plain data (no ROS import): the node turns each entry into a declared parameter with a
ParameterDescriptor, the pipeline applies the run-time ones by their ``sets``, the other
executables read the same names from a ``--params-file`` (:mod:`.file`), and
``make docs`` writes the README's table and config/stewart_fk.yaml from it (a test holds
them equal).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

from ..core.geometry import (Geometry, PAPER_BASE_PAIR_ANGLE_RAD, PAPER_BASE_RADIUS_M,
                             PAPER_HOME_LENGTH_M, PAPER_PLATFORM_PAIR_ANGLE_RAD,
                             PAPER_PLATFORM_RADIUS_M, PAPER_WORKSPACE_MAX, PAPER_WORKSPACE_MIN,
                             symmetric_geometry)
from ..core.methods import (BRANCH_GUARD_RATIO, JUMP_THRESHOLD_M, MAX_ITERATIONS, THRESHOLD_M,
                            TOLERANCE_M)

NODE_NAME = 'stewart_fk_node'


@dataclass(frozen=True)
class ParamSpec:
    """
    One parameter.

    :ivar name: dotted name, as under ``ros__parameters`` in a params file.
    :ivar kind: 'double', 'int', 'bool', 'string', 'double[]', 'int[]' or 'string[]'.
    :ivar default: the default value; None for the computed default of joint_names.
    :ivar description: meaning and unit, shown by ``ros2 param describe``.
    :ivar read_only: fixed at start (geometry, topics' meaning).
    :ivar limits: (min, max) inclusive for numbers, enforced by the descriptor.
    :ivar example: a value shown (commented) in config/stewart_fk.yaml for an empty default.
    :ivar choices: the values a string may take (empty: any).
    :ivar constraints: what a descriptor's range cannot say (``ros2 param describe`` shows
        it as the additional constraints; ``choices`` say their own).
    :ivar sets: for a run-time setting, the attribute it sets: ``solver.NAME`` of the
        pipeline's :class:`FKSolver`, ``pipeline.NAME`` of the :class:`FKPipeline` itself;
        applied at start and on every change, by :meth:`FKPipeline.configure`.
    """

    name: str
    kind: str
    default: Any
    description: str
    read_only: bool = True
    limits: Optional[Tuple[float, float]] = None
    example: str = ''
    choices: Tuple[str, ...] = ()
    sets: str = ''
    constraints: str = ''


PARAMS: Tuple[ParamSpec, ...] = (
    ParamSpec('geometry.base_points', 'double[]', [],
              'explicit base joints B_i as x1, y1, z1, x2, ... (m, base frame); empty = the '
              'symmetric layout', example='[x1, y1, z1, x2, ...]',
              constraints='3n values, n >= 6 legs; empty = the symmetric layout'),
    ParamSpec('geometry.platform_points', 'double[]', [],
              'explicit platform joints A_i as x1, y1, z1, ... (m, platform frame)',
              example='[x1, y1, z1, x2, ...]',
              constraints='3n values, as geometry.base_points'),
    ParamSpec('geometry.home_lengths', 'double[]', [],
              'explicit home lengths L0_i (m): leg lengths at zero displacement',
              example='[L0_1, L0_2, ...]',
              constraints='n values > 0, one per leg'),
    ParamSpec('geometry.base_radius', 'double', PAPER_BASE_RADIUS_M,
              'symmetric layout: base joint circle radius R (m)', limits=(1e-3, 100.0)),
    ParamSpec('geometry.platform_radius', 'double', PAPER_PLATFORM_RADIUS_M,
              'symmetric layout: platform joint circle radius r (m)', limits=(1e-3, 100.0)),
    ParamSpec('geometry.base_pair_angle', 'double', PAPER_BASE_PAIR_ANGLE_RAD,
              'symmetric layout: angle between the two base joints of a pair (rad)',
              limits=(1e-6, 2.0)),
    ParamSpec('geometry.platform_pair_angle', 'double', PAPER_PLATFORM_PAIR_ANGLE_RAD,
              'symmetric layout: angle between the two platform joints of a pair (rad)',
              limits=(1e-6, 2.0)),
    ParamSpec('geometry.home_length', 'double', PAPER_HOME_LENGTH_M,
              'symmetric layout: home length L0 of every leg (m)', limits=(1e-3, 100.0)),
    ParamSpec('workspace.min', 'double[]', list(PAPER_WORKSPACE_MIN),
              'lower pose bounds roll, pitch, yaw (rad), x, y, z (m); a solution outside '
              'the bounds is another assembly mode and is not published',
              constraints='6 values, each below workspace.max'),
    ParamSpec('workspace.max', 'double[]', list(PAPER_WORKSPACE_MAX),
              'upper pose bounds roll, pitch, yaw (rad), x, y, z (m)',
              constraints='6 values'),
    ParamSpec('joint_names', 'string[]', None,
              'JointState name of leg i, in leg order (default leg_1 ... leg_n); legs are '
              'matched by name, never by index',
              constraints='n distinct names'),
    ParamSpec('input.length_mode', 'string', 'displacement',
              "'displacement': JointState.position is L_i (m, the paper's eq. 3); 'length': "
              'the absolute leg length (m)', choices=('displacement', 'length')),
    ParamSpec('input.ignore_unknown_joints', 'bool', False,
              'ignore JointState names that are not legs (an aggregate joint_states, e.g. '
              "joint_state_broadcaster's); every leg must still be present"),
    ParamSpec('input.length_stddev', 'double[]', [1e-5],
              'actuator measurement noise (m), one value for every leg or one per leg: '
              'the covariance of platform_pose_cov',
              constraints='1 value or n values, each >= 0'),
    ParamSpec('input.stamp', 'string', 'auto',
              "the stamp of the outputs: 'header', the JointState's; 'receipt', the node's "
              "clock when it arrives (use_sim_time honoured); 'auto', the header's when not "
              'zero, else the receipt time', choices=('header', 'receipt', 'auto')),
    ParamSpec('input.max_stamp_age', 'double', 1.0,
              "a header stamp further than this (s) from the node's clock is reported once "
              '(WARN: a driver on another clock); 0 = never', limits=(0.0, 1e9)),
    ParamSpec('input.queue_depth', 'int', 1000,
              'depth of the joint_states subscription queue: inputs that arrive while the '
              'node is busy wait here, and are lost only beyond this many',
              limits=(1, 10000)),
    ParamSpec('solver.threshold', 'double', THRESHOLD_M,
              'epsilon_max (m): GNRMD until max abs(F_i) < this, then simplified Newton '
              '(eq. 15); also the deviation test of eq. (22)', read_only=False,
              limits=(1e-12, 1.0), sets='pipeline.threshold_m'),
    ParamSpec('solver.tolerance', 'double', TOLERANCE_M,
              'epsilon_min (m): converged when max abs(F_i) < this (eq. 19)', read_only=False,
              limits=(1e-15, 1e-2), sets='solver.tolerance_m'),
    ParamSpec('solver.max_iterations', 'int', MAX_ITERATIONS,
              'N: at most this many iterations per cycle (eq. 20)', read_only=False,
              limits=(1, 1000), sets='solver.max_iterations'),
    ParamSpec('solver.jump_threshold', 'double', JUMP_THRESHOLD_M,
              'an input change above this in one cycle (m, max over the legs) is a jump: '
              'solved from a cold start (network guess) instead of the previous pose; '
              '0 = never', read_only=False, limits=(0.0, 10.0), sets='solver.jump_threshold_m'),
    ParamSpec('solver.branch_guard_ratio', 'double', BRANCH_GUARD_RATIO,
              'branch guard: a warm solution that moved more than this times the change the '
              'input explains (|P - P_pre| > ratio |J+ dL| + 1e-5) is another assembly mode '
              'and is solved again from a cold start; 0 = off', read_only=False,
              limits=(0.0, 1e6), sets='solver.branch_guard_ratio'),
    ParamSpec('solver.auto_threshold', 'bool', False,
              'adapt the threshold online to the fastest value (1e-6 ... 1e-2 m); the value in '
              'force is in the diagnostics (threshold_m)', read_only=False,
              sets='pipeline.auto_threshold'),
    ParamSpec('initial_guess.model_path', 'string', '',
              "ONNX initial-guess model; '' = the bundled model when it fits the geometry"),
    ParamSpec('frame_id', 'string', 'stewart_base',
              'header.frame_id of the published pose (the base frame {L})'),
    ParamSpec('platform_frame_id', 'string', 'stewart_platform',
              'child frame of the /tf transform frame_id -> platform (the platform frame {U})'),
    ParamSpec('tf.publish', 'bool', True,
              'publish /tf (tf2_msgs/TFMessage) frame_id -> platform_frame_id per pose, where '
              'tf2_msgs is installed'),
    ParamSpec('diagnostics.period', 'double', 1.0,
              'period of the /diagnostics status (s)', read_only=False, limits=(0.05, 3600.0)),
    ParamSpec('diagnostics.stale_timeout', 'double', 1.0,
              'no input for this long (s) makes the status STALE', read_only=False,
              limits=(0.01, 3600.0)),
    ParamSpec('diagnostics.condition_warn', 'double', 100.0,
              'WARN when the condition number of the Jacobian exceeds this (a singularity '
              'is near)', read_only=False, limits=(1.0, 1e12)),
    ParamSpec('diagnostics.hardware_id', 'string', '',
              "hardware_id of the diagnostic status; '' = NAMESPACE/stewart_platform "
              '(stewart_platform at the root namespace)',
              example="'robot1/stewart_platform'"),
    ParamSpec('cpu_affinity', 'int[]', [],
              "CPUs to bind every thread of the node's process to at start, as ros2_control's "
              'cpu_affinity; empty = where the OS schedules them (docs/realtime.md)',
              example='[1]',
              constraints='distinct CPUs this process may run on'),
    ParamSpec('realtime_priority', 'int', 0,
              "SCHED_FIFO priority of every thread of the node's process, as ros2_control's "
              'thread_priority; 0 = normal scheduling. Needs an rtprio limit or CAP_SYS_NICE '
              '(docs/realtime.md)', limits=(0, 99)),
)

BY_NAME: Dict[str, ParamSpec] = {spec.name: spec for spec in PARAMS}


def defaults() -> Dict[str, Any]:
    """Return every parameter's default (joint_names: None, meaning leg_1 ... leg_n)."""
    return {spec.name: spec.default for spec in PARAMS}


def default_joint_names(n_legs: int) -> list:
    """Return leg_1 ... leg_n."""
    return [f'leg_{i + 1}' for i in range(n_legs)]


def cpus_problem(name: str, cpus: Sequence[int]) -> Optional[str]:
    """Return why ``cpus`` are not CPU numbers to bind to (negative, repeated), or None."""
    wanted = [int(cpu) for cpu in cpus]
    if min(wanted, default=0) < 0 or len(set(wanted)) != len(wanted):
        return f'{name}: CPUs must be distinct numbers >= 0, got {wanted}'
    return None


def check_value(name: str, value: Any) -> Optional[str]:
    """
    Return why ``value`` is not acceptable for the table's ``name``, or None.

    What a ParameterDescriptor cannot say: finiteness, the choices of a string, the
    per-leg noise, distinct CPUs. Names the table does not own pass (rclpy's, QoS
    overrides).
    """
    spec = BY_NAME.get(name)
    if spec is None:
        return None
    if spec.kind == 'double' and not math.isfinite(value):
        return f'{name}: must be finite'
    if spec.kind == 'double[]' and not all(math.isfinite(v) for v in value):
        return f'{name}: must hold finite values'
    if name == 'input.length_stddev' and (not value or min(value) < 0.0):
        return f'{name}: must hold one or n values >= 0 m'
    if name == 'cpu_affinity':
        return cpus_problem(name, value)
    if spec.choices and value not in spec.choices:
        return f'{name}: must be one of {spec.choices}, got {value!r}'
    return None


def check_limits(name: str, value: Any) -> Optional[str]:
    """Return why ``value`` is outside the table's range for ``name`` (the descriptor's)."""
    spec = BY_NAME.get(name)
    if spec is None or spec.limits is None or spec.kind not in ('double', 'int'):
        return None
    lo, hi = spec.limits
    if not lo <= value <= hi:
        return f'{name}: must be in [{lo:g}, {hi:g}], got {value!r}'
    return None


def merged(overrides: Mapping[str, Any]) -> Dict[str, Any]:
    """
    Return the defaults updated with ``overrides``.

    :raises ValueError: naming the parameter, for an unknown name or a bad value.
    """
    values = defaults()
    for name, value in overrides.items():
        if name not in BY_NAME:
            raise ValueError(f'unknown parameter {name!r}')
        problem = check_value(name, value) or check_limits(name, value)
        if problem:
            raise ValueError(problem)
        values[name] = value
    return values


def hardware_id_of(values: Mapping[str, Any], namespace: str) -> str:
    """Return ``diagnostics.hardware_id``, or when empty: ``namespace`` / stewart_platform."""
    given = values['diagnostics.hardware_id']
    if given:
        return given
    namespace = namespace.strip('/')
    return f'{namespace}/stewart_platform' if namespace else 'stewart_platform'


def geometry_from_params(values: Mapping[str, Any]) -> Geometry:
    """
    Build the geometry from parameter values (explicit points, else the symmetric layout).

    :raises ValueError: naming the parameter.
    """
    base = list(values['geometry.base_points'])
    platform = list(values['geometry.platform_points'])
    home = list(values['geometry.home_lengths'])
    lo = list(values['workspace.min'])
    hi = list(values['workspace.max'])
    explicit = [bool(base), bool(platform), bool(home)]
    try:
        if any(explicit):
            if not all(explicit):
                raise ValueError('geometry.base_points, geometry.platform_points and '
                                 'geometry.home_lengths must be given together')
            return Geometry(base, platform, home, lo, hi)
        return symmetric_geometry(values['geometry.base_radius'],
                                  values['geometry.platform_radius'],
                                  values['geometry.base_pair_angle'],
                                  values['geometry.platform_pair_angle'],
                                  values['geometry.home_length'], lo, hi)
    except ValueError as exc:
        text = str(exc)
        for field, param in (('base_points', 'geometry.base_points'),
                             ('platform_points', 'geometry.platform_points'),
                             ('home_lengths', 'geometry.home_lengths'),
                             ('workspace_min', 'workspace.min'),
                             ('workspace_max', 'workspace.max')):
            if text.startswith(field + ':'):
                text = param + text[len(field):]
                break
        else:
            if not text.startswith('geometry.'):
                text = 'geometry.' + text
        raise ValueError(text) from None


def joint_names_of(values: Mapping[str, Any], n_legs: int) -> List[str]:
    """
    Return the JointState name of each leg: ``joint_names``, else leg_1 ... leg_n.

    :raises ValueError: naming ``joint_names``, for another count or a repeated name.
    """
    names = list(values['joint_names'] or default_joint_names(n_legs))
    if len(names) != n_legs:
        raise ValueError(f'joint_names: {len(names)} names for {n_legs} legs')
    if len(set(names)) != n_legs:
        raise ValueError('joint_names: names must be unique')
    return names


def format_default(spec: ParamSpec) -> str:
    """Return the default as written in the README table."""
    if spec.default is None:
        return 'leg_1 ... leg_n'
    if isinstance(spec.default, str):
        return f"'{spec.default}'"
    if isinstance(spec.default, list):
        return '[' + ', '.join(f'{v:.4g}' for v in spec.default) + ']'
    if isinstance(spec.default, float):
        return f'{spec.default:.4g}'
    return str(spec.default).lower() if isinstance(spec.default, bool) else str(spec.default)


def yaml_value(value: Any) -> str:
    """Return ``value`` as the config file writes it (YAML that rclpy and PyYAML read)."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, str):
        return f"'{value}'"
    if isinstance(value, float):
        text = repr(value)
        # YAML 1.1 (PyYAML) reads 1e-08 as a string: write 1.0e-08.
        mantissa, _, exponent = text.partition('e')
        if exponent and '.' not in mantissa:
            text = f'{mantissa}.0e{exponent}'
        return text
    if isinstance(value, list):
        return '[' + ', '.join(yaml_value(v) for v in value) + ']'
    return str(value)


def render_yaml() -> str:
    """Return config/stewart_fk.yaml: every parameter at its default, commented."""
    lines = ['# stewart_fk_node parameters, every one at its default.',
             '# Generated from stewart_fk_node/params.py (the one table); units are SI.',
             '# Use: ros2 run stewart_fk_node stewart_fk_node --ros-args --params-file F',
             '#      stewart_fk_replay IN_BAG OUT_BAG --params-file F',
             '# Keyed /** so that it applies under any namespace; /robot1/stewart_fk_node:',
             '# would apply to that node alone.',
             '/**:', '  ros__parameters:']
    for spec in PARAMS:
        access = 'read-only' if spec.read_only else 'settable at run time'
        limits = f', range [{spec.limits[0]:g}, {spec.limits[1]:g}]' if spec.limits else ''
        lines.append(f'    # {spec.description} ({spec.kind}, {access}{limits})')
        if spec.default is None:
            lines.append(f'    {spec.name}: {yaml_value(default_joint_names(6))}')
        elif spec.default == []:
            # The example, not [] (which rcl reads as untyped): unset means [].
            lines.append(f'    # {spec.name}: {spec.example}  (unset: [])')
        else:
            lines.append(f'    {spec.name}: {yaml_value(spec.default)}')
    return '\n'.join(lines) + '\n'


def render_markdown() -> str:
    """Return the README's parameter table."""
    lines = ['| name | type | default | run time | meaning |', '| --- | --- | --- | --- | --- |']
    for spec in PARAMS:
        lines.append(f'| `{spec.name}` | {spec.kind} | {format_default(spec)} | '
                     f"{'read-only' if spec.read_only else 'settable'} | {spec.description} |")
    return '\n'.join(lines) + '\n'
