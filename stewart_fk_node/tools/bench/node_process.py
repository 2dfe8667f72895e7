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
The node as a process beside a bare rclpy relay: under load (``--node``) and its start.

Under load, each run is the load rig (:func:`stewart_fk_node.ros.load_rig.measure`: a
driver, the system under test, a listener, each a process): the systems below are our node
in its configurations and a bare rclpy relay that republishes each input as a PoseStamped
without solving, measured at one rate, round by round, and tabulated side by side.

At start (``--startup``), each is started as its own process and timed from the command to
the line that says it is ready (the node's "listening on", the relay's "subscribed"); its
resident memory (VmRSS) is read at that moment, then it is stopped with SIGINT. A *first*
start writes nothing (PYTHONDONTWRITEBYTECODE): what every start of a read-only install
costs, and the first after an install that left no cache; the bytecode an install compiles
(pip, colcon, make setup) is there. Every process starts in an empty directory, so that it
imports its own install, not a checkout there.
"""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import tempfile
import time
from typing import Dict, List, NamedTuple, Optional, Sequence

import numpy as np

from .report import table
from ...ros.load_rig import measure, OUTPUT_TYPES, REALTIME_PRIORITY, RIG, usage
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


READY_TIMEOUT_S = 120.0


class Launch(NamedTuple):
    """One command to start: its label, its command line and the line that says ready."""

    label: str
    command: List[str]
    ready: str


# The node and the bare rclpy relay, as this Python runs them.
LAUNCHES = (Launch('stewart_fk_node', [sys.executable, '-m', 'stewart_fk_node.ros.node_main',
                                       '--ros-args', '-r', '__node:=startup_node'],
                   'listening on'),
            Launch('bare rclpy relay (serialized, EventsExecutor)',
                   [sys.executable, '-m', RIG, 'relay_raw', '--seconds', '60', '--executor',
                    'events', '--say-ready'], 'load_relay: subscribed'))


def start_once(system: Launch, first: bool) -> Dict[str, float]:
    """Start ``system``; return its time to ready (s) and its VmRSS then (MB)."""
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE='1') if first else None
    with tempfile.TemporaryDirectory(prefix='stewart_fk_start_') as fresh:
        began = time.monotonic()
        proc = subprocess.Popen(system.command, env=env, cwd=fresh, stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE)
        try:
            ready_s = _wait_ready(proc, system.ready, began)
            rss = usage(proc.pid).rss_mb
        finally:
            proc.send_signal(signal.SIGINT)
            try:
                proc.communicate(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.communicate()
    return {'ready_s': ready_s, 'rss_mb': rss}


def _wait_ready(proc: subprocess.Popen, ready: str, began: float) -> float:
    """Return the time to ``ready`` in the process' stderr (read unbuffered, as it comes)."""
    # Unbuffered reads: a buffered readline can take the ready line into its buffer with the
    # line before it, and select() on the descriptor then waits for more that never comes.
    fd = proc.stderr.fileno()
    seen = b''
    mark = ready.encode()
    while time.monotonic() - began < READY_TIMEOUT_S:
        if not select.select([fd], [], [], 1.0)[0]:
            continue
        chunk = os.read(fd, 65536)
        if not chunk:
            break
        seen += chunk
        if mark in seen:
            return time.monotonic() - began
    last = seen.decode(errors='replace').splitlines()[-5:]
    raise RuntimeError(f'no {ready!r} line from {proc.args[:3]}: ' + '\n'.join(last))


def startup_section(rounds: int, first_rounds: Optional[int] = None) -> str:
    """Tabulate later and first starts of each system, interleaved round by round."""
    runs = {(s.label, first): [] for first in (False, True) for s in LAUNCHES}
    for first in (False, True):
        for _ in range(first_rounds or rounds if first else rounds):
            for system in LAUNCHES:
                runs[(system.label, first)].append(start_once(system, first))
    rows = []
    for (label, first), got in runs.items():
        ready, rss = (np.array([r[key] for r in got]) for key in ('ready_s', 'rss_mb'))
        relay = runs[(LAUNCHES[-1].label, first)]
        rows.append([label, 'first (no run-time cache)' if first else 'later', len(got),
                     f'{np.median(ready):.3f}', f'{ready.max():.3f}',
                     f"{np.median(ready) / np.median([r['ready_s'] for r in relay]):.2f}x",
                     f'{np.median(rss):.1f}',
                     f"{np.median(rss) / np.median([r['rss_mb'] for r in relay]):.2f}x"])
    return table(f'Start-up: command to ready, {rounds} alternating rounds (first starts: '
                 f'{first_rounds or rounds}), each process stopped with SIGINT',
                 ['system', 'start', 'runs', 'ready median s', 'ready max s', 'x relay',
                  'VmRSS when ready MB', 'x relay'], rows)
