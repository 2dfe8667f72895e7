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
from typing import Any, Callable, List, NamedTuple, Optional, Tuple

from .outcome import Cycle, FAILURE_STATUSES, REJECT_REASONS
from .statistics import PeriodStats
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


def _level(stats: PeriodStats, since_input_s: Optional[float], stale_timeout_s: float,
           condition_warn: float) -> Tuple[bytes, str]:
    """Return the level and message of one period's status (see :func:`diagnostic_fields`)."""
    if since_input_s is None or since_input_s > stale_timeout_s:
        level = LEVEL_STALE
        message = ('no input yet' if since_input_s is None
                   else f'no input for {since_input_s:.1f} s')
    elif stats.inputs and not stats.solves:
        level = LEVEL_ERROR
        message = f'no pose solved: {stats.last_message}'
    elif stats.failures or stats.rejected:
        level = LEVEL_WARN
        reasons = ', '.join(k for k, v in {**stats.failures_by_status,
                                           **stats.rejected_by_reason}.items() if v)
        message = (f'{stats.failures} failed, {stats.rejected} rejected of {stats.inputs} '
                   f'inputs ({reasons}): {stats.last_message}')
    elif stats.inputs_lost:
        level = LEVEL_WARN
        message = (f'{stats.inputs_lost} inputs lost on the way to the node (DDS dropped '
                   'them, e.g. while the node was stalled); '
                   f'{stats.solves} poses solved')
    elif stats.branch_jumps:
        level = LEVEL_WARN
        message = (f'{stats.branch_jumps} branch jumps: warm solutions that moved '
                   'further than the input explains, solved again from a cold start')
    elif stats.condition_max > condition_warn:
        level = LEVEL_WARN
        message = (f'condition number {stats.condition_max:.3g} > {condition_warn:g}: '
                   'near a singularity')
    elif stats.stamps_backwards or stats.stamps_repeated:
        level = LEVEL_WARN
        message = (f'{stats.stamps_backwards} stamps went backwards, '
                   f'{stats.stamps_repeated} repeated (solved as usual)')
    else:
        level = LEVEL_OK
        message = f'{stats.solves} poses solved'
    return level, message


class _Period(NamedTuple):
    """What the /diagnostics values of one period are made from."""

    stats: PeriodStats
    period_s: float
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


def _stat(name: str, meaning: str, form: str = '') -> _Key:
    """Return the key of the :class:`PeriodStats` field of the same name (``form``: format)."""
    return _key(name, meaning, lambda period: format(getattr(period.stats, name), form))


def _each(group: str, meaning: str, names: Tuple[str, ...], placeholder: str,
          field: str) -> _Key:
    """Return one key per entry of a :class:`PeriodStats` count, as ``group.<entry>``."""
    return _Key(f'{group}.<{placeholder}>',
                f'{meaning}: ' + ', '.join(f'`{name}`' for name in names),
                lambda period: [(f'{group}.{k}', v)
                                for k, v in getattr(period.stats, field).items()])


# The keys of a /diagnostics status, in this order: each PeriodStats field of the same name
# (test_diagnostics holds the two to one vocabulary), and the period's settings.
DIAGNOSTIC_KEYS = (
    _key('input_rate_hz', 'inputs per second over the period',
         lambda p: f'{p.stats.inputs / p.period_s:.1f}'),
    _stat('inputs', 'inputs received in the period'),
    _stat('inputs_lost', 'inputs DDS reports lost on the way (message-lost events)'),
    _stat('solves', 'poses published'),
    _stat('failures', 'solves that failed'),
    _each('failures', 'failures by status', FAILURE_STATUSES, 'status', 'failures_by_status'),
    _stat('rejected', 'inputs rejected before solving'),
    _each('rejected', 'rejects by reason', REJECT_REASONS, 'reason', 'rejected_by_reason'),
    _stat('gnrmd_iterations_mean', 'full-Jacobian steps per input, mean', '.3f'),
    _stat('gnrmd_iterations_max', 'full-Jacobian steps per input, max'),
    _stat('simplified_iterations_mean', 'simplified Newton steps per input, mean', '.3f'),
    _stat('simplified_iterations_max', 'simplified Newton steps per input, max'),
    _stat('condition_max', 'largest cond(J) seen; above `diagnostics.condition_warn`: WARN',
          '.4g'),
    _stat('bad_velocities',
          'velocity fields of the wrong count or not finite (twist from poses)'),
    _stat('stamps_backwards', 'inputs stamped before the previous one (solved as usual)'),
    _stat('stamps_repeated', 'inputs stamped as the previous one (solved as usual)'),
    _stat('network_guesses', "cold starts from the network's guess"),
    _stat('centre_cold_starts', 'cold starts from the workspace centre'),
    _stat('input_jumps',
          'warm cycles solved cold: the input moved more than `solver.jump_threshold`'),
    _stat('branch_jumps', 'warm cycles solved cold by the branch guard (WARN)'),
    _stat('solve_time_mean_us', 'time in the solver per input, mean, us', '.1f'),
    _stat('solve_time_p99_us', 'time in the solver per input, 99th percentile, us', '.1f'),
    _stat('solve_time_max_us', 'time in the solver per input, max, us', '.1f'),
    _stat('max_residual_m', 'largest max abs F_i of a published pose, m', '.3g'),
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


def diagnostic_fields(stats: PeriodStats, period_s: float,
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
    level, message = _level(stats, since_input_s, stale_timeout_s, condition_warn)
    period = _Period(stats, period_s, threshold_m, tolerance_m, auto_threshold, stamp_source)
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
