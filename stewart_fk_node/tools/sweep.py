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
``stewart_fk_replay IN --sweep NAME=V1,V2,...``: one bag solved once per value of a setting.

Any settable solver parameter; each value is read by the parameter's type, as a parameters
file types it (``1e-5`` and ``1`` are numbers for a double), and a value of another type
or out of range is refused with the words ``ros2 param set`` would print. Each value's run
is the node's pipeline over every JointState of the bag, as the replay runs it (the node's
compiled cycle, so each solve time is the one the node would report); the table gives the
work and the time per input, and the recommended value is the fastest median with no
failure (ties: the smaller p99).
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
import os
from typing import Any, Dict, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from ..params.file import rcl_scalar
from ..params.table import BY_NAME, check_value


@dataclass(frozen=True)
class SweepRow:
    """One value's run: the work and the time per input."""

    value: Any
    inputs: int
    iterations_mean: float
    iterations_max: int
    factorizations_mean: float
    solve_time_median_us: float
    solve_time_p99_us: float
    failures: int


def parse_sweep(text: str) -> Tuple[str, List[Any]]:
    """
    Return (name, values) of ``NAME=V1,V2,...``, each value read by the parameter's type.

    Scalars are typed as rcl types a parameters file (:func:`params_file.rcl_scalar`); for a
    double an integer is its value as a double (a user types 1e-5 or 1 for a threshold).

    :raises ValueError: with the refusal ``ros2 param set`` prints (``Setting parameter
        failed: ...``) for a read-only parameter, another type or a value out of range; or
        naming the parameter when it is not one of the node's.
    """
    name, sep, listed = text.partition('=')
    spec = BY_NAME.get(name)
    if sep and listed and spec is not None and spec.read_only:
        raise ValueError(f'Setting parameter failed: Trying to set a read-only parameter: '
                         f'{name}.')
    if not sep or not listed or spec is None or not name.startswith('solver.'):
        settable = sorted(s.name for s in BY_NAME.values()
                          if not s.read_only and s.name.startswith('solver.'))
        raise ValueError(f'--sweep: NAME=V1,V2,... with NAME a solver parameter '
                         f'({", ".join(settable)}), got {text!r}')
    values = []
    for item in listed.split(','):
        value = rcl_scalar(item.strip())
        if spec.kind == 'double' and type(value) is int:
            value = float(value)
        values.append(_checked(name, spec, value))
    if len(set(map(repr, values))) != len(values):
        raise ValueError(f'--sweep: {name} values repeat: {listed}')
    return name, values


_TYPE_NAMES = {bool: 'Type.BOOL', int: 'Type.INTEGER', float: 'Type.DOUBLE', str: 'Type.STRING'}
_KIND_TYPES = {'double': float, 'int': int, 'bool': bool}


def _checked(name: str, spec, value: Any) -> Any:
    """Return ``value`` if rclpy would take it for ``spec``, else its refusal as ValueError."""
    wanted = _KIND_TYPES.get(spec.kind)
    got = type(value) if type(value) in _TYPE_NAMES else str
    if wanted is None or got is not wanted:
        expected = _TYPE_NAMES.get(wanted, spec.kind)
        raise ValueError('Setting parameter failed: Wrong parameter type, expected '
                         f"'{expected}' got '{_TYPE_NAMES[got]}'")
    if spec.limits is not None and not spec.limits[0] <= value <= spec.limits[1]:
        low, high = spec.limits
        dot = '.' if spec.kind == 'int' else ''  # rclpy's two range messages differ so
        raise ValueError(f'Setting parameter failed: Parameter {name} out of range{dot} Min: '
                         f'{low:g}, Max: {high:g}, value: {value}')
    problem = check_value(name, value)
    if problem:
        raise ValueError(f'Setting parameter failed: {problem}')
    return value


def read_inputs(bag: str, topic: str) -> List[Tuple[int, bytes, str]]:
    """
    Return (receive time, raw CDR, type) of every JointState of ``topic`` in ``bag``.

    :raises ReplayError: for a bag that cannot be read, or no such topic.
    """
    from rosbags.rosbag2 import Reader, ReaderError
    from .replay import _input_connections, ReplayError
    try:
        with Reader(bag) as reader:
            connections = _input_connections(reader, bag, topic)
            return [(t, bytes(raw), c.msgtype)
                    for c, t, raw in reader.messages(connections=connections)]
    except (ReaderError, OSError, ValueError) as exc:
        raise ReplayError(f'cannot read bag {bag!r}: {exc}') from None


class _Connection(NamedTuple):
    """What the replay's general way reads of a message's connection."""

    msgtype: str


def solve_with(values: Dict[str, Any], inputs: Sequence[Tuple[int, bytes, str]],
               value: Any) -> SweepRow:
    """
    Solve every input with the node's pipeline for ``values``; return the value's row.

    As the replay solves them (the node's compiled cycle, the general way for the rest), so
    each solve time is the one the node reports: the solve's own, not a Python call's.
    """
    from .replay import _pipeline, _typestore, solve_messages
    from ..pipeline.stamps import InputStamps
    pipeline = _pipeline(values)
    messages = ((_Connection(msgtype), timestamp, raw) for timestamp, raw, msgtype in inputs)
    solve_messages(pipeline, messages, InputStamps(values['input.stamp'], 0.0), _typestore())
    stats = pipeline.stats
    iterations = [g + s for g, s in zip(stats.gnrmd_iterations, stats.simplified_iterations)]
    times_us = np.array(stats.times_s) * 1e6 if stats.times_s else np.zeros(1)
    failures = sum(stats.failures.values()) + sum(stats.rejected.values())
    return SweepRow(value, len(inputs), float(np.mean(iterations)) if iterations else 0.0,
                    int(max(iterations, default=0)),
                    stats.factorizations / len(iterations) if iterations else 0.0,
                    float(np.median(times_us)), float(np.percentile(times_us, 99)), failures)


def _solve_one(job) -> SweepRow:
    values, inputs, value = job
    return solve_with(values, inputs, value)


def sweep(bag: str, values: Dict[str, Any], name: str, candidates: Sequence[Any],
          input_topic: str = 'joint_states', jobs: int = 1) -> List[SweepRow]:
    """Solve ``bag`` once per value of ``name``; return one row per value, in their order."""
    inputs = read_inputs(bag, input_topic)
    runs = [({**values, name: value}, inputs, value) for value in candidates]
    workers = (os.cpu_count() or 1) if jobs == 0 else jobs
    if workers <= 1 or len(runs) == 1:
        return [_solve_one(run) for run in runs]
    with ProcessPoolExecutor(max_workers=min(workers, len(runs))) as pool:
        return list(pool.map(_solve_one, runs))


def recommended(rows: Sequence[SweepRow]) -> Optional[Any]:
    """Return the value with the fastest median and no failure (ties: smaller p99), or None."""
    clean = [row for row in rows if row.failures == 0]
    if not clean:
        return None
    best = min(clean, key=lambda row: (round(row.solve_time_median_us, 1),
                                       row.solve_time_p99_us))
    return best.value


def table(name: str, rows: Sequence[SweepRow]) -> str:
    """Return the rows as a markdown table, the recommended value marked."""
    best = recommended(rows)
    lines = [f'| {name} | inputs | iterations mean / max | factorizations mean | solve median '
             'us | solve p99 us | failures |', '|---|---|---|---|---|---|---|']
    for row in rows:
        mark = ' (recommended)' if row.value == best and best is not None else ''
        lines.append(f'| {row.value}{mark} | {row.inputs} | {row.iterations_mean:.3f} / '
                     f'{row.iterations_max} | {row.factorizations_mean:.3f} | '
                     f'{row.solve_time_median_us:.2f} | {row.solve_time_p99_us:.2f} | '
                     f'{row.failures} |')
    return '\n'.join(lines) + '\n'


def report(name: str, rows: Sequence[SweepRow]) -> Dict[str, Any]:
    """Return the sweep as ``--report`` writes it: parameter, rows, recommended."""
    return {'parameter': name, 'rows': [asdict(row) for row in rows],
            'recommended': recommended(rows)}


def plot(name: str, rows: Sequence[SweepRow], path: str) -> None:
    """Draw the median and p99 solve time and the iterations per value into ``path`` (PNG)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    labels = [str(row.value) for row in rows]
    x = np.arange(len(rows))
    figure, (times, work) = plt.subplots(1, 2, figsize=(10, 4))
    times.bar(x - 0.2, [r.solve_time_median_us for r in rows], 0.4, label='median')
    times.bar(x + 0.2, [r.solve_time_p99_us for r in rows], 0.4, label='p99')
    times.set_ylabel('solve time per input (us)')
    work.bar(x, [r.iterations_mean for r in rows], 0.6, label='iterations (mean)')
    work.plot(x, [r.factorizations_mean for r in rows], 'ko-', label='factorizations (mean)')
    for axes in (times, work):
        axes.set_xticks(x, labels)
        axes.set_xlabel(name)
        axes.legend()
    for k, row in enumerate(rows):
        if row.failures:
            times.annotate(f'{row.failures} failed', (k, row.solve_time_p99_us), ha='center')
    best = recommended(rows)
    figure.suptitle(f'stewart_fk_replay --sweep {name}: recommended {best}')
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)
