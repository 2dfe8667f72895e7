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
The node's diagnostics as plain data: one period's status and one cycle's solver stats.

Pure formatting (no ROS import): the node encodes these into ``/diagnostics`` and
``~/solver_stats``, the replay tool into its output bag.
"""

from __future__ import annotations

import math
from typing import Any, Dict, List, Optional, Tuple

from .core import Status
from .pipeline import Cycle, FAILURE_STATUSES, REJECT_REASONS
from .wire.cdr import diagnostic_array
from .wire.text import fixed_text, general_text

# diagnostic_msgs/DiagnosticStatus levels (its byte constants).
LEVEL_OK = b'\x00'
LEVEL_WARN = b'\x01'
LEVEL_ERROR = b'\x02'
LEVEL_STALE = b'\x03'


def status_name(node_name: str) -> str:
    """Return the name of a node's /diagnostics status (its fully qualified name, no '/')."""
    return f'{node_name}: forward kinematics'


def stats_status_name(node_name: str) -> str:
    """Return the name of a node's per-cycle ``~/solver_stats`` status."""
    return f'{node_name}: solver_stats'


def _level(snapshot: Dict[str, Any], failures: int, rejected: int,
           since_input_s: Optional[float], stale_timeout_s: float,
           condition_warn: float) -> Tuple[bytes, str]:
    """Return the level and message of one period's status (see :func:`diagnostic_fields`)."""
    inputs = snapshot['inputs']
    if since_input_s is None or since_input_s > stale_timeout_s:
        level = LEVEL_STALE
        message = ('no input yet' if since_input_s is None
                   else f'no input for {since_input_s:.1f} s')
    elif inputs and not snapshot['solves']:
        level = LEVEL_ERROR
        message = f'no pose solved: {snapshot["last_message"]}'
    elif failures or rejected:
        level = LEVEL_WARN
        reasons = ', '.join(k for k, v in {**snapshot['failures'], **snapshot['rejected']}.items()
                            if v)
        message = (f'{failures} failed, {rejected} rejected of {inputs} inputs ({reasons}): '
                   f'{snapshot["last_message"]}')
    elif snapshot['lost']:
        level = LEVEL_WARN
        message = (f'{snapshot["lost"]} inputs lost on the way to the node (DDS dropped '
                   'them, e.g. while the node was stalled); '
                   f'{snapshot["solves"]} poses solved')
    elif snapshot['jumps']['branch']:
        level = LEVEL_WARN
        message = (f'{snapshot["jumps"]["branch"]} branch jumps: warm solutions that moved '
                   'further than the input explains, solved again from a cold start')
    elif snapshot['max_condition'] > condition_warn:
        level = LEVEL_WARN
        message = (f'condition number {snapshot["max_condition"]:.3g} > {condition_warn:g}: '
                   'near a singularity')
    elif snapshot['stamps_backwards'] or snapshot['stamps_repeated']:
        level = LEVEL_WARN
        message = (f'{snapshot["stamps_backwards"]} stamps went backwards, '
                   f'{snapshot["stamps_repeated"]} repeated (solved as usual)')
    else:
        level = LEVEL_OK
        message = f'{snapshot["solves"]} poses solved'
    return level, message


def diagnostic_fields(snapshot: Dict[str, Any], period_s: float,
                      since_input_s: Optional[float], stale_timeout_s: float,
                      threshold_m: float, tolerance_m: float,
                      condition_warn: float = math.inf, auto_threshold: bool = False,
                      stamp_source: str = 'header'
                      ) -> Tuple[bytes, str, List[Tuple[str, str]]]:
    """
    Return the level, message and key/values of one period's status, as diagnostic_updater's.

    The level is one of the LEVEL_ byte constants; the values are (key, text) pairs.

    Level: STALE without input for ``stale_timeout_s``; ERROR when inputs came and none was
    solved; WARN when any failed, was rejected or was lost, the branch guard fired, stamps went
    backwards or repeated, or the Jacobian's condition number exceeded ``condition_warn``;
    else OK.
    """
    failures = sum(snapshot['failures'].values())
    rejected = sum(snapshot['rejected'].values())
    inputs = snapshot['inputs']
    level, message = _level(snapshot, failures, rejected, since_input_s, stale_timeout_s,
                            condition_warn)
    values = [
        ('input_rate_hz', f'{inputs / period_s:.1f}'),
        ('inputs', inputs),
        ('inputs_lost', snapshot['lost']),
        ('solves', snapshot['solves']),
        ('failures', failures),
        *((f'failures.{k}', v) for k, v in snapshot['failures'].items()),
        ('rejected', rejected),
        *((f'rejected.{k}', v) for k, v in snapshot['rejected'].items()),
        ('gnrmd_iterations_mean', f'{snapshot["gnrmd_iterations_mean"]:.3f}'),
        ('gnrmd_iterations_max', snapshot['gnrmd_iterations_max']),
        ('simplified_iterations_mean', f'{snapshot["simplified_iterations_mean"]:.3f}'),
        ('simplified_iterations_max', snapshot['simplified_iterations_max']),
        ('condition_max', f'{snapshot["max_condition"]:.4g}'),
        ('bad_velocities', snapshot['bad_velocities']),
        ('stamps_backwards', snapshot['stamps_backwards']),
        ('stamps_repeated', snapshot['stamps_repeated']),
        ('network_guesses', snapshot['cold_starts']['network']),
        ('centre_cold_starts', snapshot['cold_starts']['centre']),
        ('input_jumps', snapshot['jumps']['input']),
        ('branch_jumps', snapshot['jumps']['branch']),
        ('solve_time_mean_us', f'{snapshot["time_mean_us"]:.1f}'),
        ('solve_time_p99_us', f'{snapshot["time_p99_us"]:.1f}'),
        ('solve_time_max_us', f'{snapshot["time_max_us"]:.1f}'),
        ('max_residual_m', f'{snapshot["max_residual_m"]:.3g}'),
        ('threshold_m', f'{threshold_m:g}'),
        ('tolerance_m', f'{tolerance_m:g}'),
        ('auto_threshold', str(auto_threshold)),
        ('stamp_source', stamp_source),
    ]
    return level, message, [(key, str(value)) for key, value in values]


# The per-cycle solver stats (~/solver_stats, and the replay's output bag): the values of one
# diagnostic_msgs/DiagnosticStatus, in this order, with their meaning (the README's table).
STATS_FIELDS = (
    ('iterations', 'steps taken: full-Jacobian + simplified Newton (eq. 20 caps them)'),
    ('gnrmd_iterations', 'full-Jacobian (GNRMD) steps'),
    ('simplified_iterations', 'simplified Newton steps with the fixed C (eq. 16)'),
    ('factorizations', 'Jacobian pseudoinverses computed'),
    ('solve_time_us', 'time in the solver, us'),
    ('residual_max_m', 'max abs F_i at the pose, m'),
    ('cold_start', '`True` when solved from a guess, not the previous pose'),
    ('guess', 'the first iterate: `previous`, `network` or `centre`'),
    ('threshold_m', "epsilon_max in force (the tuner's with `solver.auto_threshold`), m"),
    ('condition', 'cond(J) = norm(J) norm(J+) (1-norms) where C was last factorized'),
    ('jump', '`input` or `branch` when a warm cycle was solved cold instead, else empty'),
)
STATS_KEYS = tuple(key for key, _ in STATS_FIELDS)

# The keys of a /diagnostics status, in this order, with their meaning; ``<status>`` and
# ``<reason>`` stand for one key per failure status and per reject reason.
DIAGNOSTIC_FIELDS = (
    ('input_rate_hz', 'inputs per second over the period'),
    ('inputs', 'inputs received in the period'),
    ('inputs_lost', 'inputs DDS reports lost on the way (message-lost events)'),
    ('solves', 'poses published'),
    ('failures', 'solves that failed'),
    ('failures.<status>', 'failures by status: ' + ', '.join(f'`{s}`' for s in FAILURE_STATUSES)),
    ('rejected', 'inputs rejected before solving'),
    ('rejected.<reason>', 'rejects by reason: ' + ', '.join(f'`{r}`' for r in REJECT_REASONS)),
    ('gnrmd_iterations_mean', 'full-Jacobian steps per input, mean'),
    ('gnrmd_iterations_max', 'full-Jacobian steps per input, max'),
    ('simplified_iterations_mean', 'simplified Newton steps per input, mean'),
    ('simplified_iterations_max', 'simplified Newton steps per input, max'),
    ('condition_max', 'largest cond(J) seen; above `diagnostics.condition_warn`: WARN'),
    ('bad_velocities', 'velocity fields of the wrong count or not finite (twist from poses)'),
    ('stamps_backwards', 'inputs stamped before the previous one (solved as usual)'),
    ('stamps_repeated', 'inputs stamped as the previous one (solved as usual)'),
    ('network_guesses', "cold starts from the network's guess"),
    ('centre_cold_starts', 'cold starts from the workspace centre'),
    ('input_jumps', 'warm cycles solved cold: the input moved more than `solver.jump_threshold`'),
    ('branch_jumps', 'warm cycles solved cold by the branch guard (WARN)'),
    ('solve_time_mean_us', 'time in the solver per input, mean, us'),
    ('solve_time_p99_us', 'time in the solver per input, 99th percentile, us'),
    ('solve_time_max_us', 'time in the solver per input, max, us'),
    ('max_residual_m', 'largest max abs F_i of a published pose, m'),
    ('threshold_m', 'epsilon_max in force, m'),
    ('tolerance_m', 'epsilon_min, m'),
    ('auto_threshold', 'whether the threshold is tuned online'),
    ('stamp_source', 'the stamp of the outputs (`input.stamp`): `header`, `receipt`, or '
                     "`auto: header` / `auto: receipt` (auto's choice for the last input)"),
)


def _key_table(fields) -> str:
    lines = ['| key | meaning |', '| --- | --- |']
    lines += [f'| `{key}` | {meaning} |' for key, meaning in fields]
    return '\n'.join(lines) + '\n'


def render_stats_table() -> str:
    """Return the README's table of the ~/solver_stats keys."""
    return _key_table(STATS_FIELDS)


def render_diagnostics_table() -> str:
    """Return the README's table of the /diagnostics keys."""
    return _key_table(DIAGNOSTIC_FIELDS)


def stats_array(sec: int, nanosec: int, name: str, hardware_id: str, cycle: Cycle,
                threshold_m: float) -> bytes:
    """
    Return one cycle's ``~/solver_stats`` as a serialized DiagnosticArray, stamped like it.

    OK for a solved cycle, ERROR otherwise (:func:`stats_fields`): the node's and the replay
    tool's, and what the compiled cycle writes in the steady state.
    """
    ok, message, fields = stats_fields(cycle, threshold_m)
    return diagnostic_array(sec, nanosec, '', (LEVEL_OK if ok else LEVEL_ERROR)[0], name,
                            message, hardware_id, tuple(zip(STATS_KEYS, fields)))


def stats_fields(cycle: Cycle, threshold_m: float) -> Tuple[bool, str, Tuple[str, ...]]:
    """
    Return (ok, message, values as strings in STATS_KEYS order) for one cycle.

    A rejected input has empty values and the reason in the message. The numbers are
    formatted as the compiled cycle formats them (:mod:`stewart_fk_node.wire.text`).
    """
    result = cycle.result
    if result is None:
        return False, f'rejected ({cycle.reject}): {cycle.message}', ('',) * len(STATS_KEYS)
    ok = result.status is Status.CONVERGED
    message = result.status.value if ok else f'{result.status.value}: {result.message}'
    return ok, message, (
        str(result.iterations), str(result.gnrmd_iterations),
        str(result.simplified_iterations), str(result.factorizations),
        fixed_text(cycle.solve_time_s * 1e6, 1), general_text(result.residual_max_m, 3),
        str(result.cold_start), result.guess, general_text(threshold_m, 6),
        general_text(result.condition, 4), result.jump)
