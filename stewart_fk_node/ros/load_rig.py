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
The load rig: a JointState driver, a bare rclpy relay, a latency listener, and their run.

Each is a process of its own, ``python -m stewart_fk_node.ros.load_rig ROLE``, as in a real
system; :func:`measure` starts the three beside the system under test (the node, or the relay
as the floor of rclpy and DDS on the machine) and returns the figures: ``stewart_fk_bench
--node`` tabulates them, tests hold the node's behaviour under load with them. The driver
stamps each message with the send time (system clock), the listener records the latency from
stamp to arrival of every pose; each prints its figures as JSON lines on stdout, which
:func:`measure` reads. The system's CPU and resident memory come from /proc.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from typing import Dict, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from .cli import EXECUTORS
from .process import make_executor, spin_until
from .threads import pin_process, set_realtime_priority
from ..wire import cdr

ROLES = ('driver', 'relay_raw', 'listener')
RIG = 'stewart_fk_node.ros.load_rig'  # python -m RIG ROLE
# SCHED_FIFO priority of the real-time runs: low, above every normal thread, below the
# kernel's own real-time threads (threaded interrupts run at 50).
REALTIME_PRIORITY = 10


def _spin(executor, seconds: float) -> None:
    """Spin as the node does (process.spin_until), for ``seconds`` or until SIGINT."""
    from rclpy.executors import ExternalShutdownException
    try:
        spin_until(executor, seconds=seconds)
    except (ExternalShutdownException, KeyboardInterrupt):
        pass  # terminated by the bench


def run_driver(rate: float, seconds: float, settle: float, priority: int = 0) -> None:
    """
    Publish eq. (23) JointStates at ``rate`` Hz once subscribed; print the count.

    It publishes bytes from :class:`cdr.JointStateWriter` (nearly as cheap as a C++ driver's
    publish) rather than rclpy message objects, whose cost would be taken from the cores it
    shares with the system under test.

    :param priority: run this process's threads under SCHED_FIFO at this priority (0: not).
    """
    import rclpy
    from sensor_msgs.msg import JointState
    from ..core import paper_preset
    from ..core.trajectories import sample

    rclpy.init()
    node = rclpy.create_node('load_driver')
    pub = node.create_publisher(JointState, 'joint_states', 100)
    if priority:
        set_realtime_priority(priority, '--priority')
    count = int(round(rate * seconds))
    block = min(count, int(rate * 20))
    disp, _ = sample('eq23', paper_preset(), np.arange(block) / rate)
    rows = disp.tolist()
    names = [f'leg_{i + 1}' for i in range(6)]
    deadline = time.monotonic() + 60.0
    # The system under test is still starting (imports, model) until it subscribes (the
    # listener reported its own match before this process was started).
    while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(settle)
    print(json.dumps({'start': True}), flush=True)
    period = 1.0 / rate
    start = time.perf_counter()
    cpu_start = time.process_time()  # all threads: the DDS ones too
    writer = cdr.JointStateWriter(names)
    for k in range(count):
        target = start + k * period
        delay = target - time.perf_counter()
        if delay > 0:
            time.sleep(delay)  # timer-paced: no busy loop
        now = time.time_ns()  # the system clock, as a ROS clock's now() and the listener
        pub.publish(writer.write(now // 1_000_000_000, now % 1_000_000_000, rows[k % block]))
    print(json.dumps({'sent': count, 'seconds': time.perf_counter() - start,
                      'cpu_seconds': time.process_time() - cpu_start}), flush=True)
    time.sleep(0.5)
    node.destroy_node()
    rclpy.try_shutdown()


def run_relay(seconds: float, executor_kind: str, cpus: Sequence[int] = (), priority: int = 0,
              say_ready: bool = False) -> None:
    """
    Republish each JointState as a PoseStamped with its stamp, no solving.

    It takes and publishes serialized messages, copying the stamp's bytes: the node's I/O
    path without its work, the floor of rclpy and DDS on the machine.
    :param cpus: bind the relay's threads to these CPUs, as the node's ``cpu_affinity``.
    :param priority: SCHED_FIFO priority of its threads, as the node's ``realtime_priority``.
    :param say_ready: say so on stderr once subscribed (the start-up bench's mark).
    """
    import rclpy
    from geometry_msgs.msg import PoseStamped
    from rclpy.qos import qos_profile_sensor_data, QoSProfile
    from sensor_msgs.msg import JointState

    rclpy.init()
    node = rclpy.create_node('load_relay')
    pub = node.create_publisher(PoseStamped, 'platform_pose', 10)
    template = bytearray(cdr.pose_stamped(0, 0, '', (0.0,) * 7))

    def relay_raw(data: bytes):
        template[4:12] = data[4:12]  # the stamp, after the 4-byte encapsulation header
        pub.publish(bytes(template))

    qos = QoSProfile(depth=10, reliability=qos_profile_sensor_data.reliability,
                     history=qos_profile_sensor_data.history)
    node.create_subscription(JointState, 'joint_states', relay_raw, qos, raw=True)
    if say_ready:
        print('load_relay: subscribed', file=sys.stderr, flush=True)
    executor = make_executor(executor_kind)
    executor.add_node(node)
    if cpus:
        pin_process(cpus, '--cpu')
    if priority:
        set_realtime_priority(priority, '--priority')
    _spin(executor, seconds)
    node.destroy_node()
    rclpy.try_shutdown()


LISTENER_POLL_S = 0.002


def run_listener(seconds: float, expected: int, priority: int = 0,
                 subscribe: Sequence[str] = ()) -> None:
    """
    Record the latency of each pose, stamp to arrival; print the figures as JSON.

    The measuring side shares the 2 cores with the system under test, so it does as little
    per message as it can: it takes the poses serialized and reads only their stamps, and it
    spins no executor but takes whatever arrived every :data:`LISTENER_POLL_S` seconds.
    Arrival is Fast DDS's reception timestamp (system clock, taken by its receive thread as
    the sample reaches this process), so the polling delays no figure; an executor's callback
    per pose would add this process's own wake-up to each. ``priority`` > 0 runs its threads
    under SCHED_FIFO, the receive thread that stamps the arrival among them.
    """
    import rclpy
    from geometry_msgs.msg import PoseStamped
    from rclpy.signals import SignalHandlerOptions

    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node('load_listener')
    latencies = np.zeros(expected + 1000)
    stamps = np.zeros(expected + 1000, dtype=np.int64)
    received = [0]

    def record(raw: bytes, arrival_ns: int) -> None:
        k = received[0]
        if k < latencies.size:
            sec, nanosec = cdr.stamp(raw)
            stamp = sec * 1_000_000_000 + nanosec
            latencies[k] = (arrival_ns - stamp) * 1e-6  # the driver stamps with this clock
            stamps[k] = stamp
        received[0] = k + 1

    subscription = node.create_subscription(
        PoseStamped, 'platform_pose', lambda raw: record(raw, time.time_ns()), 1000, raw=True)
    # The other outputs, subscribed as a recorder would (reliable, default depth) so that
    # the node computes them; their samples are left to the reader's history: the measuring
    # side pays nothing for them, and latency stays the pose's.
    extras = [node.create_subscription(OUTPUT_TYPES[topic](), topic, lambda raw: None, 10,
                                       raw=True) for topic in subscribe]
    if priority:
        set_realtime_priority(priority, '--priority')
    stop = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(True))  # from measure(): report
    deadline = time.monotonic() + 60.0
    # Ready once matched with the system's publisher: poses sent before that are lost to a
    # volatile subscriber, and the driver must not start until then.
    while subscription.get_publisher_count() == 0 and time.monotonic() < deadline:
        time.sleep(0.05)
    print(json.dumps({'ready': subscription.get_publisher_count() > 0}), flush=True)
    end = time.monotonic() + seconds
    _poll(subscription, record, lambda: stop or time.monotonic() >= end, LISTENER_POLL_S)
    n = min(received[0], latencies.size)
    lat = latencies[:n]
    print(json.dumps({
        'received': received[0], 'unique': int(np.unique(stamps[:n]).size),
        'p50_ms': float(np.median(lat)) if n else None,
        'p99_ms': float(np.percentile(lat, 99)) if n else None,
        'max_ms': float(lat.max()) if n else None,
        'extras_taken': _drain(subscribe, extras)}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


def _drain(topics: Sequence[str], subscriptions) -> Dict[str, int]:
    """Take what waits in each other output's reader: proof that the node published it."""
    taken = {}
    for topic, subscription in zip(topics, subscriptions):
        handle = subscription.handle
        with handle:
            taken[topic] = sum(1 for _ in iter(
                lambda: handle.take_message(OUTPUT_TYPES[topic](), True), None))
    return taken


def _poll(subscription, record, done, poll_s: float) -> None:
    """Every ``poll_s`` s, take what arrived, with Fast DDS's reception time, until done()."""
    from geometry_msgs.msg import PoseStamped
    handle = subscription.handle
    with handle:
        take = handle.take_message
        while not done():
            time.sleep(poll_s)
            while True:
                taken = take(PoseStamped, True)
                if taken is None:
                    break
                record(taken[0], taken[1]['received_timestamp'])


def _type(module: str, name: str):
    return lambda: getattr(__import__(module, fromlist=[name]), name)


# The node's outputs a listener may subscribe to besides the pose, and their types.
OUTPUT_TYPES = {
    'stewart_fk_node/solver_stats': _type('diagnostic_msgs.msg', 'DiagnosticArray'),
    'platform_pose_cov': _type('geometry_msgs.msg', 'PoseWithCovarianceStamped'),
    'platform_twist': _type('geometry_msgs.msg', 'TwistStamped'),
    'stewart_fk_node/markers': _type('visualization_msgs.msg', 'MarkerArray'),
    '/diagnostics': _type('diagnostic_msgs.msg', 'DiagnosticArray'),
}


# -- running the rig ------------------------------------------------------------------


class Usage(NamedTuple):
    """What a process has used so far, from /proc."""

    cpu_s: float  # user + system time of all its threads
    rss_mb: float  # resident memory now (VmRSS)


def usage(pid: int) -> Usage:
    """Read the CPU time and resident memory of process ``pid``."""
    with open(f'/proc/{pid}/stat') as handle:
        fields = handle.read().rsplit(')', 1)[1].split()
    ticks = int(fields[11]) + int(fields[12])  # utime + stime
    rss_kb = 0
    with open(f'/proc/{pid}/status') as handle:
        for line in handle:
            if line.startswith('VmRSS:'):
                rss_kb = int(line.split()[1])
    return Usage(ticks / os.sysconf('SC_CLK_TCK'), rss_kb / 1024.0)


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
    ``listener_cpu_percent``): what the measuring side takes of the machine's cores.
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
    if system == 'relay_raw':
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
    cpu0, rss0 = usage(sut.pid)
    listener_cpu0 = usage(listener.pid).cpu_s
    t0 = time.monotonic()
    rss_samples: List[float] = []  # MB, every 0.5 s
    if stall is not None:
        time.sleep(stall[0])
        sut.send_signal(signal.SIGSTOP)
        time.sleep(stall[1])
        sut.send_signal(signal.SIGCONT)
    while driver.poll() is None:
        time.sleep(0.5)
        rss_samples.append(usage(sut.pid).rss_mb)
    cpu1, rss1 = usage(sut.pid)
    wall = time.monotonic() - t0
    listener_cpu1 = usage(listener.pid).cpu_s
    report = json.loads(driver.stdout.read().strip().splitlines()[-1])
    time.sleep(1.0)  # poses still in flight
    listener.send_signal(signal.SIGINT)  # it prints its figures and exits
    out, _ = listener.communicate(timeout=30)
    result = json.loads(out.strip().splitlines()[-1])
    # Memory after warm-up: the sample at a tenth of the run (first-call arenas, caches).
    warm = rss_samples[len(rss_samples) // 10] if rss_samples else rss0
    result.update({'sent': report['sent'], 'cpu_percent': 100.0 * (cpu1 - cpu0) / wall,
                   'driver_cpu_percent': 100.0 * report['cpu_seconds'] / report['seconds'],
                   'listener_cpu_percent': 100.0 * (listener_cpu1 - listener_cpu0) / wall,
                   'rss_start_mb': rss0, 'rss_warm_mb': warm, 'rss_end_mb': rss1})
    return result


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run one role of the rig (the bench and the tests start its processes)."""
    parser = argparse.ArgumentParser(prog='python -m stewart_fk_node.ros.load_rig')
    parser.add_argument('role', choices=ROLES)
    parser.add_argument('--rate', type=float, default=500.0)
    parser.add_argument('--seconds', type=float, default=10.0)
    parser.add_argument('--settle', type=float, default=2.0)
    parser.add_argument('--expected', type=int, default=10000)
    parser.add_argument('--executor', choices=EXECUTORS, default='single')
    parser.add_argument('--cpu', type=int, action='append', default=[],
                        help='relay: bind its threads to this CPU (repeatable)')
    parser.add_argument('--priority', type=int, default=0,
                        help='run its threads under SCHED_FIFO at this priority (0: not)')
    parser.add_argument('--subscribe', action='append', default=[], choices=OUTPUT_TYPES,
                        help='listener: also subscribe to this output of the node')
    parser.add_argument('--say-ready', action='store_true',
                        help="relay: say 'load_relay: subscribed' on stderr once subscribed")
    args = parser.parse_args(argv)
    if args.role == 'driver':
        run_driver(args.rate, args.seconds, args.settle, args.priority)
    elif args.role == 'relay_raw':
        run_relay(args.seconds, args.executor, cpus=args.cpu, priority=args.priority,
                  say_ready=args.say_ready)
    else:
        run_listener(args.seconds, args.expected, args.priority, args.subscribe)
    return 0


if __name__ == '__main__':
    sys.exit(main())
