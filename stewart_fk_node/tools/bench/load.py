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
The node under load from other processes (``stewart_fk_bench --node``).

Each run is the load rig (:func:`stewart_fk_node.ros.load_rig.measure`: a driver, the system
under test, a listener, each a process): the systems below are our node in its
configurations and a bare rclpy relay that republishes each input as a PoseStamped without
solving, measured at one rate, round by round, and tabulated side by side.
"""

from __future__ import annotations

from typing import Dict, List, NamedTuple, Optional, Sequence

import numpy as np

from .report import table
from ...ros.load_rig import measure, OUTPUT_TYPES, REALTIME_PRIORITY
from ...ros.threads import available_cpus, realtime_refusal


def pinned_cpu() -> Optional[int]:
    """Return the CPU the pinned systems run on (the last this process may use), or None."""
    cpus = available_cpus()
    return cpus[-1] if len(cpus) > 1 else None


# Sets of outputs subscribed (--outputs), the pose always.
OUTPUT_SETS = {
    'pose': (),
    'stats': ('stewart_fk_node/solver_stats',),
    'cov_twist': ('platform_pose_cov', 'platform_twist'),
    'all': tuple(OUTPUT_TYPES),
}


class System(NamedTuple):
    """A system under test: what :func:`measure` runs, and how."""

    label: str
    program: str  # 'node', or the rig's serialized relay ('relay_raw')
    pinned: bool = False  # its threads on one CPU (pinned_cpu())
    options: Sequence[str] = ()  # the node's own options
    realtime: bool = False  # driver, system and listener under SCHED_FIFO


# Each with the EventsExecutor; the relay runs as any rclpy program does, without the node's
# DDS profile.
SYSTEMS = {
    'relay_raw': System('bare relay, serialized I/O', 'relay_raw'),
    'relay_raw_pinned': System('bare relay, serialized I/O, on one CPU', 'relay_raw',
                               pinned=True),
    'relay_raw_realtime': System('bare relay, serialized I/O; all SCHED_FIFO', 'relay_raw',
                                 realtime=True),
    'node_no_profile': System('stewart_fk_node, --no-dds-profile', 'node',
                              options=('--no-dds-profile',)),
    'node_events': System('stewart_fk_node (defaults)', 'node'),
    'node_pinned': System('stewart_fk_node, cpu_affinity [one CPU]', 'node', pinned=True),
    'node_realtime': System('stewart_fk_node, realtime_priority; all SCHED_FIFO', 'node',
                            realtime=True),
}


def available_systems(keys: Sequence[str]) -> List[str]:
    """
    Return the ``keys`` this machine can run, in order.

    Pinned systems need a second CPU (the driver and the listener keep the others); the
    real-time ones need the right to SCHED_FIFO (:func:`threads.realtime_refusal`).
    """
    pinned_ok = pinned_cpu() is not None
    realtime_ok = not realtime_refusal(REALTIME_PRIORITY)
    return [key for key in keys if (pinned_ok or not SYSTEMS[key].pinned)
            and (realtime_ok or not SYSTEMS[key].realtime)]


def node_section(rate: float, seconds: float, rounds: int,
                 systems: Sequence[str] = tuple(SYSTEMS),
                 output_sets: Sequence[str] = ('pose',)) -> str:
    """
    Tabulate the node beside the bare relay at one rate, runs interleaved round by round.

    :param output_sets: keys of :data:`OUTPUT_SETS`: each node system is measured with the
        listener subscribed to each set (the relays publish the pose only); a row's CPU is
        also given over its pose-only row's.
    """
    cpu = pinned_cpu()
    runs_of: Dict[str, tuple] = {}  # row label: (system, outputs subscribed, pose-only row)
    for system in (SYSTEMS[key] for key in available_systems(systems)):
        label = system.label.replace('[one CPU]', f'[{cpu}]')
        sets = output_sets if system.program == 'node' else ('pose',)
        for outputs in sets:
            pose_only = f'{label}; subscribed: pose' if len(sets) > 1 else label
            name = pose_only if outputs == 'pose' else f'{pose_only} + {outputs}'
            runs_of[name] = (system, OUTPUT_SETS[outputs], pose_only)
    results: Dict[str, List[Dict]] = {label: [] for label in runs_of}
    for k in range(rounds):
        for label in list(runs_of) if k % 2 == 0 else reversed(list(runs_of)):
            system, subscribe, _ = runs_of[label]
            results[label].append(measure(
                system.program, rate, seconds, 'events', cpu=cpu if system.pinned else None,
                node_options=system.options,
                realtime_priority=REALTIME_PRIORITY if system.realtime else None,
                subscribe=subscribe))
    rows = [_node_row(label, runs, results.get(runs_of[label][2]) if runs_of[label][2] != label
                      else None) for label, runs in results.items()]
    return table(f'The node under load: {rate:g} Hz for {seconds:g} s x {rounds} rounds '
                 '(driver, system and listener in separate processes, EventsExecutor; latency '
                 "= stamp to arrival in the listener's process; \"one CPU\": all the threads "
                 'of the system under test bound to that CPU, driver and listener unbound; '
                 '"all SCHED_FIFO": every thread of the driver, the system and the listener '
                 f'at real-time priority {REALTIME_PRIORITY})',
                 ['system', 'poses / inputs', 'p50 ms', 'p99 ms', 'max ms', 'CPU % of a core',
                  'CPU / pose only', 'driver + listener CPU %', 'RSS after warm-up MB',
                  'RSS growth after warm-up MB'], rows)


def _mean(runs: List[Dict], key: str) -> float:
    values = [r[key] for r in runs if r.get(key) is not None]
    return float(np.mean(values)) if values else float('nan')


def _node_row(label: str, runs: List[Dict], pose_only: Optional[List[Dict]]) -> list:
    """Return a row of node_section's table: the runs' figures, the CPU over pose-only's."""
    sent = sum(r['sent'] for r in runs)
    got = sum(r['unique'] for r in runs)
    ratio = '' if pose_only is None else \
        f"{_mean(runs, 'cpu_percent') / _mean(pose_only, 'cpu_percent'):.2f}"
    return [label, f'{got}/{sent}', f"{_mean(runs, 'p50_ms'):.3f}",
            f"{_mean(runs, 'p99_ms'):.3f}", f"{max(r['max_ms'] or 0 for r in runs):.2f}",
            f"{_mean(runs, 'cpu_percent'):.1f}", ratio,
            f"{_mean(runs, 'driver_cpu_percent'):.0f} + "
            f"{_mean(runs, 'listener_cpu_percent'):.0f}",
            f"{_mean(runs, 'rss_warm_mb'):.1f}",
            f"{_mean(runs, 'rss_end_mb') - _mean(runs, 'rss_warm_mb'):+.1f}"]
