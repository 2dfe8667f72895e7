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
What a start costs: the command to "listening on", and the node's memory then.

Each system is started as its own process and timed from the command to the line that says
it is ready (the node's "listening on", the bare relay's "subscribed"); its resident memory
(VmRSS) is read at that moment, then it is stopped with SIGINT. Runs alternate between the
systems, round by round. A *first* start writes nothing (PYTHONDONTWRITEBYTECODE): what
every start of a read-only install costs, and the first after an install that left no
cache; the bytecode an install compiles (pip, colcon, make setup) is there. Every process
starts in an empty directory, so that it imports its own install, not a checkout there.
"""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import tempfile
import time
from typing import Dict, List, NamedTuple, Optional

import numpy as np

from .report import table
from ...ros.load_rig import usage

READY_TIMEOUT_S = 120.0


class System(NamedTuple):
    """One command to start: its label, its command line and the line that says ready."""

    label: str
    command: List[str]
    ready: str


def systems() -> List[System]:
    """Return the node and the bare rclpy relay, as this Python runs them."""
    node = ['-m', 'stewart_fk_node.ros.node_main', '--ros-args', '-r', '__node:=startup_node']
    relay = ['-m', 'stewart_fk_node.ros.load_rig', 'relay_raw', '--seconds', '60',
             '--executor', 'events', '--say-ready']
    return [System('stewart_fk_node', [sys.executable, *node], 'listening on'),
            System('bare rclpy relay (serialized, EventsExecutor)', [sys.executable, *relay],
                   'load_relay: subscribed')]


def start_once(system: System, first: bool) -> Dict[str, float]:
    """Start ``system``; return its time to ready (s) and its VmRSS then (MB)."""
    env = dict(os.environ)
    with tempfile.TemporaryDirectory(prefix='stewart_fk_start_') as fresh:
        if first:
            env['PYTHONDONTWRITEBYTECODE'] = '1'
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
    found = systems()
    runs = {(s.label, first): [] for first in (False, True) for s in found}
    for first in (False, True):
        for _ in range(first_rounds or rounds if first else rounds):
            for system in found:
                runs[(system.label, first)].append(start_once(system, first))
    rows = []
    for (label, first), got in runs.items():
        ready, rss = (np.array([r[key] for r in got]) for key in ('ready_s', 'rss_mb'))
        relay = runs[(found[-1].label, first)]
        rows.append([label, 'first (no run-time cache)' if first else 'later', len(got),
                     f'{np.median(ready):.3f}', f'{ready.max():.3f}',
                     f"{np.median(ready) / np.median([r['ready_s'] for r in relay]):.2f}x",
                     f'{np.median(rss):.1f}',
                     f"{np.median(rss) / np.median([r['rss_mb'] for r in relay]):.2f}x"])
    return table(f'Start-up: command to ready, {rounds} alternating rounds (first starts: '
                 f'{first_rounds or rounds}), each process stopped with SIGINT',
                 ['system', 'start', 'runs', 'ready median s', 'ready max s', 'x relay',
                  'VmRSS when ready MB', 'x relay'], rows)
