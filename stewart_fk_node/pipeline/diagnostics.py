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
from typing import Any, Callable, Dict, List, NamedTuple, Optional, Tuple

from .outcome import Cycle, FAILURE_STATUSES, REJECT_REASONS
from ..core import FKResult, Status
from ..wire.cdr import diagnostic_array
from ..wire.text import fixed_text, general_text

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


class _Period(NamedTuple):
    """What the /diagnostics values of one period are made from."""

    snapshot: Dict[str, Any]
    period_s: float
    failures: int
    rejected: int
    threshold_m: float
    tolerance_m: float
    auto_threshold: bool
    stamp_source: str


class _Key(NamedTuple):
    """
    One /diagnostics key: its name, its meaning (the README's table) and its values.

    :ivar values: the (key, value) pairs of a period; one, or one per failure status or
        reject reason for a name such as ``failures.<status>``.
    """

    name: str
    meaning: str
    values: Callable[[_Period], List[Tuple[str, Any]]]


def _key(name: str, meaning: str, value: Callable[[_Period], Any]) -> _Key:
    return _Key(name, meaning, lambda period: [(name, value(period))])


def _count(name: str, meaning: str, field: str) -> _Key:
    """Return the key of the snapshot's own count ``field``."""
    return _key(name, meaning, lambda period: period.snapshot[field])


def _each(group: str, meaning: str, names: Tuple[str, ...], placeholder: str) -> _Key:
    """Return one key per entry of the snapshot's ``group`` count, as ``group.<entry>``."""
    return _Key(f'{group}.<{placeholder}>',
                f'{meaning}: ' + ', '.join(f'`{name}`' for name in names),
                lambda period: [(f'{group}.{k}', v) for k, v in period.snapshot[group].items()])


# The keys of a /diagnostics status, in this order.
DIAGNOSTIC_KEYS = (
    _key('input_rate_hz', 'inputs per second over the period',
         lambda p: f'{p.snapshot["inputs"] / p.period_s:.1f}'),
    _count('inputs', 'inputs received in the period', 'inputs'),
    _count('inputs_lost', 'inputs DDS reports lost on the way (message-lost events)', 'lost'),
    _count('solves', 'poses published', 'solves'),
    _key('failures', 'solves that failed', lambda p: p.failures),
    _each('failures', 'failures by status', FAILURE_STATUSES, 'status'),
    _key('rejected', 'inputs rejected before solving', lambda p: p.rejected),
    _each('rejected', 'rejects by reason', REJECT_REASONS, 'reason'),
    _key('gnrmd_iterations_mean', 'full-Jacobian steps per input, mean',
         lambda p: f'{p.snapshot["gnrmd_iterations_mean"]:.3f}'),
    _count('gnrmd_iterations_max', 'full-Jacobian steps per input, max',
           'gnrmd_iterations_max'),
    _key('simplified_iterations_mean', 'simplified Newton steps per input, mean',
         lambda p: f'{p.snapshot["simplified_iterations_mean"]:.3f}'),
    _count('simplified_iterations_max', 'simplified Newton steps per input, max',
           'simplified_iterations_max'),
    _key('condition_max', 'largest cond(J) seen; above `diagnostics.condition_warn`: WARN',
         lambda p: f'{p.snapshot["max_condition"]:.4g}'),
    _count('bad_velocities',
           'velocity fields of the wrong count or not finite (twist from poses)',
           'bad_velocities'),
    _count('stamps_backwards', 'inputs stamped before the previous one (solved as usual)',
           'stamps_backwards'),
    _count('stamps_repeated', 'inputs stamped as the previous one (solved as usual)',
           'stamps_repeated'),
    _key('network_guesses', "cold starts from the network's guess",
         lambda p: p.snapshot['cold_starts']['network']),
    _key('centre_cold_starts', 'cold starts from the workspace centre',
         lambda p: p.snapshot['cold_starts']['centre']),
    _key('input_jumps',
         'warm cycles solved cold: the input moved more than `solver.jump_threshold`',
         lambda p: p.snapshot['jumps']['input']),
    _key('branch_jumps', 'warm cycles solved cold by the branch guard (WARN)',
         lambda p: p.snapshot['jumps']['branch']),
    _key('solve_time_mean_us', 'time in the solver per input, mean, us',
         lambda p: f'{p.snapshot["time_mean_us"]:.1f}'),
    _key('solve_time_p99_us', 'time in the solver per input, 99th percentile, us',
         lambda p: f'{p.snapshot["time_p99_us"]:.1f}'),
    _key('solve_time_max_us', 'time in the solver per input, max, us',
         lambda p: f'{p.snapshot["time_max_us"]:.1f}'),
    _key('max_residual_m', 'largest max abs F_i of a published pose, m',
         lambda p: f'{p.snapshot["max_residual_m"]:.3g}'),
    _key('threshold_m', 'epsilon_max in force, m', lambda p: f'{p.threshold_m:g}'),
    _key('tolerance_m', 'epsilon_min, m', lambda p: f'{p.tolerance_m:g}'),
    _key('auto_threshold', 'whether the threshold is tuned online',
         lambda p: p.auto_threshold),
    _key('stamp_source', 'the stamp of the outputs (`input.stamp`): `header`, `receipt`, or '
         "`auto: header` / `auto: receipt` (auto's choice for the last input)",
         lambda p: p.stamp_source),
)
# (key, meaning) of each: ``<status>`` and ``<reason>`` stand for one key per failure status
# and per reject reason.
DIAGNOSTIC_FIELDS = tuple((key.name, key.meaning) for key in DIAGNOSTIC_KEYS)


def diagnostic_fields(snapshot: Dict[str, Any], period_s: float,
                      since_input_s: Optional[float], stale_timeout_s: float,
                      threshold_m: float, tolerance_m: float,
                      condition_warn: float = math.inf, auto_threshold: bool = False,
                      stamp_source: str = 'header'
                      ) -> Tuple[bytes, str, List[Tuple[str, str]]]:
    """
    Return the level, message and key/values of one period's status, as diagnostic_updater's.

    The level is one of the LEVEL_ byte constants; the values are (key, text) pairs in
    :data:`DIAGNOSTIC_KEYS` order.

    Level: STALE without input for ``stale_timeout_s``; ERROR when inputs came and none was
    solved; WARN when any failed, was rejected or was lost, the branch guard fired, stamps went
    backwards or repeated, or the Jacobian's condition number exceeded ``condition_warn``;
    else OK.
    """
    failures = sum(snapshot['failures'].values())
    rejected = sum(snapshot['rejected'].values())
    level, message = _level(snapshot, failures, rejected, since_input_s, stale_timeout_s,
                            condition_warn)
    period = _Period(snapshot, period_s, failures, rejected, threshold_m, tolerance_m,
                     auto_threshold, stamp_source)
    return level, message, [(name, str(value)) for key in DIAGNOSTIC_KEYS
                            for name, value in key.values(period)]


class _Stat(NamedTuple):
    """One ~/solver_stats key: its name, meaning (the README's table) and value's text."""

    name: str
    meaning: str
    text: Callable[[FKResult, float, float], str]  # (result, solve time s, threshold m)


# The per-cycle solver stats (~/solver_stats, and the replay's output bag): the values of one
# diagnostic_msgs/DiagnosticStatus, in this order. The numbers are formatted as the compiled
# cycle formats them (:mod:`stewart_fk_node.wire.text`).
STATS = (
    _Stat('iterations', 'steps taken: full-Jacobian + simplified Newton (eq. 20 caps them)',
          lambda r, t, th: str(r.iterations)),
    _Stat('gnrmd_iterations', 'full-Jacobian (GNRMD) steps',
          lambda r, t, th: str(r.gnrmd_iterations)),
    _Stat('simplified_iterations', 'simplified Newton steps with the fixed C (eq. 16)',
          lambda r, t, th: str(r.simplified_iterations)),
    _Stat('factorizations', 'Jacobian pseudoinverses computed',
          lambda r, t, th: str(r.factorizations)),
    _Stat('solve_time_us', 'time in the solver, us', lambda r, t, th: fixed_text(t * 1e6, 1)),
    _Stat('residual_max_m', 'max abs F_i at the pose, m',
          lambda r, t, th: general_text(r.residual_max_m, 3)),
    _Stat('cold_start', '`True` when solved from a guess, not the previous pose',
          lambda r, t, th: str(r.cold_start)),
    _Stat('guess', 'the first iterate: `previous`, `network` or `centre`',
          lambda r, t, th: r.guess),
    _Stat('threshold_m', "epsilon_max in force (the tuner's with `solver.auto_threshold`), m",
          lambda r, t, th: general_text(th, 6)),
    _Stat('condition', 'cond(J) = norm(J) norm(J+) (1-norms) where C was last factorized',
          lambda r, t, th: general_text(r.condition, 4)),
    _Stat('jump', '`input` or `branch` when a warm cycle was solved cold instead, else empty',
          lambda r, t, th: r.jump),
)
STATS_FIELDS = tuple((stat.name, stat.meaning) for stat in STATS)
STATS_KEYS = tuple(stat.name for stat in STATS)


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

    A rejected input has empty values and the reason in the message (see :data:`STATS`).
    """
    result = cycle.result
    if result is None:
        return False, f'rejected ({cycle.reject}): {cycle.message}', ('',) * len(STATS_KEYS)
    ok = result.status is Status.CONVERGED
    message = result.status.value if ok else f'{result.status.value}: {result.message}'
    return ok, message, tuple(stat.text(result, cycle.solve_time_s, threshold_m)
                              for stat in STATS)
