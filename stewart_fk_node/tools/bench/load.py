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

Three processes per run, as in a real system (:mod:`stewart_fk_node.ros.load_rig`): a driver
publishing JointState at a fixed rate (stamped with the send time), the system under test
(our node, or a bare rclpy relay that republishes each input as a PoseStamped without
solving), and a listener that records the latency from stamp to arrival of every pose. Node
CPU and resident memory come from /proc.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from typing import Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np

from .report import table
from ...ros.load_rig import OUTPUT_TYPES
from ...ros.threads import available_cpus, realtime_refusal

RIG = 'stewart_fk_node.ros.load_rig'  # python -m RIG ROLE: the rig's processes


def _proc_cpu_rss(pid: int):
    with open(f'/proc/{pid}/stat') as handle:
        fields = handle.read().rsplit(')', 1)[1].split()
    ticks = int(fields[11]) + int(fields[12])  # utime + stime
    rss_kb = 0
    with open(f'/proc/{pid}/status') as handle:
        for line in handle:
            if line.startswith('VmRSS:'):
                rss_kb = int(line.split()[1])
    return ticks / os.sysconf('SC_CLK_TCK'), rss_kb / 1024.0


def pinned_cpu() -> Optional[int]:
    """Return the CPU the pinned systems run on (the last this process may use), or None."""
    cpus = available_cpus()
    return cpus[-1] if len(cpus) > 1 else None


def measure(system: str, rate: float, seconds: float, executor_kind: str = 'single',
            settle: float = 3.0, cpu: Optional[int] = None, node_params: Sequence[str] = (),
            stall: Optional[Tuple[float, float]] = None,
            node_options: Sequence[str] = (), realtime_priority: Optional[int] = None,
            subscribe: Sequence[str] = ()) -> Dict[str, float]:
    """
    One run: driver + system under test + listener; returns the figures.

    :param cpu: bind the system under test's threads to this CPU (the node's
        ``cpu_affinity``); the driver and the listener run where the OS puts them.
    :param node_params: ``name:=value`` parameters for the node.
    :param stall: (after s, for s): stop the system under test (SIGSTOP, every thread) this
        long after the driver started, then let it go on (SIGCONT): a stall as a busy machine
        or a VM's stolen time makes one, at a known time and length.
    :param node_options: the node's own options (e.g. ``--no-dds-profile``).
    :param realtime_priority: run the driver, the listener and the system under test (the
        node's ``realtime_priority``) under SCHED_FIFO at this priority, as on a real-time
        setup where the platform's driver and the controller are real-time too.

    The result holds the driver's and the listener's CPU too (``driver_cpu_percent``,
    ``listener_cpu_percent``): what the measuring side takes of the 2 cores.
    """
    env = dict(os.environ)
    python = sys.executable
    total = settle + seconds + 120.0  # upper bounds: the processes are stopped sooner
    sut_cmd = _system_command(system, executor_kind, total + 1.0, cpu, realtime_priority,
                              node_params, node_options)
    priority = ['--priority', str(realtime_priority)] if realtime_priority else []
    expected = int(round(rate * seconds))
    sut = subprocess.Popen(sut_cmd, env=env, stdout=subprocess.DEVNULL)
    extra = [arg for topic in subscribe for arg in ('--subscribe', topic)]
    listener = subprocess.Popen([python, '-m', RIG, 'listener',
                                 '--seconds', str(total), '--expected', str(expected),
                                 *priority, *extra],
                                env=env, stdout=subprocess.PIPE, text=True)
    listener.stdout.readline()  # matched with the system under test (or gave up after 60 s)
    driver = subprocess.Popen([python, '-m', RIG, 'driver',
                               '--rate', str(rate), '--seconds', str(seconds), '--settle',
                               str(settle - 1.0), *priority],
                              env=env, stdout=subprocess.PIPE, text=True)
    try:
        driver.stdout.readline()  # the driver starts publishing now
        return _watch(sut, driver, listener, stall)
    finally:
        for proc in (driver, listener, sut):
            if proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    proc.kill()


def _system_command(system: str, executor_kind: str, seconds: float, cpu: Optional[int],
                    realtime_priority: Optional[int], node_params: Sequence[str],
                    node_options: Sequence[str]) -> List[str]:
    """Return the command line of the system under test: a bare relay or the node."""
    python = sys.executable
    if system in ('relay', 'relay_raw'):
        command = [python, '-m', RIG, system, '--seconds',
                   str(seconds), '--executor', executor_kind]
        if cpu is not None:
            command += ['--cpu', str(cpu)]
        if realtime_priority:
            command += ['--priority', str(realtime_priority)]
        return command
    command = [python, '-m', 'stewart_fk_node.ros.node_main', '--executor', executor_kind,
               *node_options, '--ros-args', '--log-level', 'warn']
    if cpu is not None:
        command += ['-p', f'cpu_affinity:=[{cpu}]']
    if realtime_priority:
        command += ['-p', f'realtime_priority:={realtime_priority}']
    for param in node_params:
        command += ['-p', param]
    return command


def _watch(sut: subprocess.Popen, driver: subprocess.Popen, listener: subprocess.Popen,
           stall: Optional[Tuple[float, float]]) -> Dict[str, float]:
    """Sample the system's CPU and memory while the driver runs; collect every figure."""
    cpu0, rss0 = _proc_cpu_rss(sut.pid)
    listener_cpu0 = _proc_cpu_rss(listener.pid)[0]
    t0 = time.monotonic()
    samples: List[Tuple[float, float, float]] = []  # (s since start, CPU s, RSS MB)
    if stall is not None:
        time.sleep(stall[0])
        sut.send_signal(signal.SIGSTOP)
        time.sleep(stall[1])
        sut.send_signal(signal.SIGCONT)
    while driver.poll() is None:
        time.sleep(0.5)
        samples.append((time.monotonic() - t0, *_proc_cpu_rss(sut.pid)))
    cpu1, rss1 = _proc_cpu_rss(sut.pid)
    wall = time.monotonic() - t0
    listener_cpu1 = _proc_cpu_rss(listener.pid)[0]
    report = json.loads(driver.stdout.read().strip().splitlines()[-1])
    time.sleep(1.0)  # poses still in flight
    listener.send_signal(signal.SIGINT)  # it prints its figures and exits
    out, _ = listener.communicate(timeout=30)
    result = json.loads(out.strip().splitlines()[-1])
    # Memory after warm-up: the sample at a tenth of the run (first-call arenas, caches).
    warm = samples[len(samples) // 10][2] if samples else rss0
    result.update({'sent': report['sent'], 'cpu_percent': 100.0 * (cpu1 - cpu0) / wall,
                   'driver_cpu_percent': 100.0 * report['cpu_seconds'] / report['seconds'],
                   'listener_cpu_percent': 100.0 * (listener_cpu1 - listener_cpu0) / wall,
                   'rss_start_mb': rss0, 'rss_warm_mb': warm, 'rss_end_mb': rss1,
                   'timeline': timeline((0.0, cpu0, rss0), samples)})
    return result


def timeline(start: Tuple[float, float, float], samples: Sequence[Tuple[float, float, float]],
             parts: int = 10) -> List[Tuple[float, float, float]]:
    """
    Split the run into ``parts`` spans: (end s, CPU % of a core over it, RSS MB at its end).

    :param start: (0, CPU s, RSS MB) when the driver started.
    :param samples: (s since start, CPU s, RSS MB), in time order.
    """
    if not samples:
        return []
    wall = samples[-1][0]
    out = []
    previous = start
    for k in range(1, parts + 1):
        # the last sample at or before the span's end (the spans are >= the 0.5 s sampling)
        at = max((sample for sample in samples if sample[0] <= wall * k / parts + 1e-9),
                 key=lambda sample: sample[0], default=samples[0])
        if at[0] > previous[0]:
            out.append((at[0], 100.0 * (at[1] - previous[1]) / (at[0] - previous[0]), at[2]))
            previous = at
    return out


# SCHED_FIFO priority of the real-time systems: low, above every normal thread, below the
# kernel's own real-time threads (threaded interrupts run at 50).
REALTIME_PRIORITY = 10


# Sets of outputs subscribed (--outputs), the pose always.
OUTPUT_SETS = {
    'pose': (),
    'stats': ('stewart_fk_node/solver_stats',),
    'cov_twist': ('platform_pose_cov', 'platform_twist'),
    'all': tuple(OUTPUT_TYPES),
}

# key: (label, system, executor, pinned: threads on one CPU, see pinned_cpu(), the node's
# options, realtime: the driver, the system and the listener all under SCHED_FIFO at
# REALTIME_PRIORITY). The relays run as any rclpy program does: without the node's DDS
# profile.
SYSTEMS = {
    'relay_single': ('bare relay, default executor', 'relay', 'single', False, (), False),
    'relay_events': ('bare relay, EventsExecutor', 'relay', 'events', False, (), False),
    'relay_raw': ('bare relay, serialized I/O, EventsExecutor', 'relay_raw', 'events', False,
                  (), False),
    'relay_raw_pinned': ('bare relay, serialized I/O, EventsExecutor, on one CPU',
                         'relay_raw', 'events', True, (), False),
    'relay_raw_realtime': ('bare relay, serialized I/O, EventsExecutor; all SCHED_FIFO',
                           'relay_raw', 'events', False, (), True),
    'node_single': ('stewart_fk_node, default executor', 'node', 'single', False, (), False),
    'node_no_profile': ('stewart_fk_node, EventsExecutor, --no-dds-profile', 'node', 'events',
                        False, ('--no-dds-profile',), False),
    'node_events': ('stewart_fk_node, EventsExecutor (default)', 'node', 'events', False, (),
                    False),
    'node_pinned': ('stewart_fk_node, EventsExecutor, cpu_affinity [one CPU]', 'node',
                    'events', True, (), False),
    'node_realtime': ('stewart_fk_node, EventsExecutor, realtime_priority; all SCHED_FIFO',
                      'node', 'events', False, (), True),
}


def available_systems(keys: Sequence[str]) -> List[str]:
    """
    Return the ``keys`` this machine can run, in order.

    Pinned systems need a second CPU (the driver and the listener keep the others); the
    real-time ones need the right to SCHED_FIFO (:func:`affinity.realtime_refusal`).
    """
    pinned_ok = pinned_cpu() is not None
    realtime_ok = not realtime_refusal(REALTIME_PRIORITY)
    return [key for key in keys if (pinned_ok or not SYSTEMS[key][3])
            and (realtime_ok or not SYSTEMS[key][5])]


def node_section(rate: float, seconds: float, rounds: int,
                 systems: Sequence[str] = tuple(SYSTEMS), over_time: bool = False,
                 output_sets: Sequence[str] = ('pose',)) -> str:
    """
    Tabulate the node beside the bare relay at one rate, runs interleaved round by round.

    :param over_time: add a table of each system's CPU and resident memory in tenths of
        its first round.
    :param output_sets: keys of :data:`OUTPUT_SETS`: each node system is measured with the
        listener subscribed to each set (the relays publish the pose only).
    """
    cpu = pinned_cpu()
    chosen = [SYSTEMS[key] for key in available_systems(systems)]
    runs_of: List[Tuple[str, tuple, tuple]] = []
    base_of: Dict[str, str] = {}  # a row's pose-only row, for the CPU ratio
    for label, system, kind, pinned, options, realtime in chosen:
        label = label.replace('[one CPU]', f'[{cpu}]') if pinned else label
        sets = output_sets if system == 'node' else ('pose',)
        for outputs in sets:
            name = label
            if len(output_sets) > 1 and system == 'node':
                name = f'{name}; subscribed: pose + {outputs}' if outputs != 'pose' \
                    else f'{name}; subscribed: pose'
            runs_of.append((name, (system, kind, pinned, options, realtime,
                                   OUTPUT_SETS[outputs])))
            base_of[name] = name.replace(f'; subscribed: pose + {outputs}',
                                         '; subscribed: pose')
    results: Dict[str, List[Dict]] = {label: [] for label, _ in runs_of}
    for k in range(rounds):
        for label, (system, kind, pinned, options, realtime, subscribe) in (
                runs_of if k % 2 == 0 else reversed(runs_of)):
            results[label].append(measure(
                system, rate, seconds, kind, cpu=cpu if pinned else None,
                node_options=options,
                realtime_priority=REALTIME_PRIORITY if realtime else None,
                subscribe=subscribe))
    rows = []
    for label, runs in results.items():
        base = base_of.get(label, label)
        ratio = _mean(runs, 'cpu_percent') / _mean(results[base], 'cpu_percent') \
            if base != label and base in results else None
        rows.append(_node_row(label, runs, ratio))
    text = table(f'The node under load: {rate:g} Hz for {seconds:g} s x {rounds} rounds '
                 '(driver, system and listener in separate processes; latency = stamp to '
                 "arrival in the listener's process; \"one CPU\": all the threads of the "
                 'system under test bound to that CPU, driver and listener unbound; "all '
                 'SCHED_FIFO": every thread of the driver, the system and the listener at '
                 f'real-time priority {REALTIME_PRIORITY})',
                 ['system', 'poses / inputs', 'p50 ms', 'p99 ms', 'max ms', 'CPU % of a core',
                  'CPU / pose only', 'driver + listener CPU %', 'RSS after warm-up MB',
                  'RSS growth after warm-up MB'], rows)
    if over_time:
        spans = {label: runs[0]['timeline'] for label, runs in results.items()}
        width = max(len(span) for span in spans.values())
        header = ['system'] + [f'{k + 1}/{width}' for k in range(width)]
        rows = [[label] + [f'{cpu:.1f} % {rss:.1f}' for _, cpu, rss in span]
                + [''] * (width - len(span)) for label, span in spans.items()]
        text += '\n' + table(f'Over time, {rate:g} Hz: CPU % of a core in each tenth of the '
                             f'{seconds:g} s run, and resident memory (MB) at its end',
                             header, rows)
    return text


def _mean(runs: List[Dict], key: str) -> float:
    values = [r[key] for r in runs if r.get(key) is not None]
    return float(np.mean(values)) if values else float('nan')


def _node_row(label: str, runs: List[Dict], cpu_ratio: Optional[float]) -> list:
    """Return a row of node_section's table: the runs' figures, the CPU over pose-only's."""
    sent = sum(r['sent'] for r in runs)
    got = sum(r['unique'] for r in runs)
    return [label, f'{got}/{sent}', f"{_mean(runs, 'p50_ms'):.3f}",
            f"{_mean(runs, 'p99_ms'):.3f}", f"{max(r['max_ms'] or 0 for r in runs):.2f}",
            f"{_mean(runs, 'cpu_percent'):.1f}",
            '' if cpu_ratio is None else f'{cpu_ratio:.2f}',
            f"{_mean(runs, 'driver_cpu_percent'):.0f} + "
            f"{_mean(runs, 'listener_cpu_percent'):.0f}",
            f"{_mean(runs, 'rss_warm_mb'):.1f}",
            f"{_mean(runs, 'rss_end_mb') - _mean(runs, 'rss_warm_mb'):+.1f}"]


# (rate Hz, stall s, input.queue_depth): 100 was the default before 1000; the last row is
# longer than Fast DDS's shared-memory port queue (512 messages) holds, whatever the depth.
STALLS = ((500.0, 0.3, 100), (500.0, 0.3, 1000), (2000.0, 0.2, 100), (2000.0, 0.2, 1000),
          (2000.0, 0.4, 2000))


def stall_section(seconds: float = 3.0) -> str:
    """Tabulate what the node answers when its process stops (SIGSTOP) under load."""
    rows = []
    for rate, stall, depth in STALLS:
        result = measure('node', rate, seconds, 'events', settle=2.0,
                         node_params=[f'input.queue_depth:={depth}'],
                         stall=(seconds / 3.0, stall))
        queued = int(round(rate * stall))
        rows.append([f'{rate:g}', f'{stall * 1e3:.0f} ({queued} inputs)', depth,
                     f"{result['unique']}/{result['sent']}", f"{result['max_ms']:.1f}"])
    return table(f'The node stopped (SIGSTOP, all threads) {seconds / 3.0:g} s into a '
                 f'{seconds:g} s run, then continued (driver, node and listener in separate '
                 'processes)',
                 ['rate Hz', 'stall ms', 'input.queue_depth', 'poses / inputs',
                  'max latency ms'], rows)


def soak_sections(scale: float = 1.0) -> Iterator[str]:
    """
    Issue 8's load runs: 500 Hz for 10 min and 2 kHz for 2 min (times ``scale``).

    Each table is yielded as soon as it is measured: the 500 Hz one is 40 minutes in.
    """
    systems = ('relay_events', 'relay_raw', 'node_events', 'node_pinned')
    # 2 kHz is where scheduling is most of the tail: the real-time pair too.
    for rate, seconds, more in ((500.0, 600.0, ()),
                                (2000.0, 120.0, ('relay_raw_realtime', 'node_realtime'))):
        yield node_section(rate, seconds * scale, 1, systems + more, over_time=True)
