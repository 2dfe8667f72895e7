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
Where and how every thread of this process runs (``cpu_affinity``, ``realtime_priority``).

Each message crosses three threads of the node's process (the DDS receive thread, the
executor thread, the DDS event thread), and its CPU time is mostly those hand-offs. A hand-off
to a thread that sleeps on another CPU costs an inter-processor interrupt; on one CPU it is a
plain switch. Like ros2_control's ``cpu_affinity``, binding is off unless asked for: the
chosen CPU must have room for the node.

Each hand-off also waits until the OS lets the woken thread run: under the normal policy a
busy CPU first finishes its current thread's slice. SCHED_FIFO threads run as soon as they
are woken. Like ros2_control's ``thread_priority``, that needs the right to (an rtprio limit
or CAP_SYS_NICE); unlike it, it is off unless asked for. docs/realtime.md says when each
pays off.
"""

from __future__ import annotations

import os
import threading
from typing import List, Sequence

from ..params.table import cpus_problem


def available_cpus() -> List[int]:
    """Return the CPUs this process may run on (empty where the OS cannot tell)."""
    if not hasattr(os, 'sched_getaffinity'):
        return []
    return sorted(os.sched_getaffinity(0))


def pin_process(cpus: Sequence[int], name: str = 'cpu_affinity') -> int:
    """
    Bind every thread of this process, and so the threads they start later, to ``cpus``.

    Threads started before the call (DDS, onnxruntime) are rebound one by one through
    ``/proc/self/task``; threads inherit the mask of the thread that starts them.

    :param cpus: CPU numbers, each one this process may run on.
    :param name: the parameter named in errors.
    :return: the number of threads bound.
    :raises ValueError: naming ``name``, for an empty, negative, repeated or unavailable CPU,
        or on an OS without thread affinity (not Linux).
    """
    wanted = check_cpus(cpus, name)
    return _each_thread(lambda tid: os.sched_setaffinity(tid, wanted))


def check_cpus(cpus: Sequence[int], name: str = 'cpu_affinity') -> List[int]:
    """
    Return ``cpus`` as :func:`pin_process` would bind them, changing nothing.

    :raises ValueError: as :func:`pin_process`.
    """
    wanted = [int(cpu) for cpu in cpus]
    if not wanted:
        raise ValueError(f'{name}: expected at least one CPU')
    problem = cpus_problem(name, wanted)
    if problem:
        raise ValueError(problem)
    if not hasattr(os, 'sched_setaffinity') or not os.path.isdir('/proc/self/task'):
        raise ValueError(f'{name}: binding threads to CPUs needs Linux')
    allowed = available_cpus()
    missing = sorted(set(wanted) - set(allowed))
    if missing:
        raise ValueError(f'{name}: CPU {missing} not available to this process (it may run '
                         f'on {allowed})')
    return wanted


def _each_thread(apply) -> int:
    """Call ``apply(tid)`` for every thread of this process; return how many it reached."""
    done = 0
    for entry in os.listdir('/proc/self/task'):
        try:
            apply(int(entry))
        except ProcessLookupError:
            continue  # the thread ended meanwhile
        done += 1
    return done


def _check_priority(priority: int, name: str) -> int:
    if not hasattr(os, 'sched_setscheduler') or not os.path.isdir('/proc/self/task'):
        raise ValueError(f'{name}: real-time scheduling of threads needs Linux')
    top = os.sched_get_priority_max(os.SCHED_FIFO)
    value = int(priority)
    if not 1 <= value <= top:
        raise ValueError(f'{name}: SCHED_FIFO priorities are 1 ... {top}, got {value}')
    return value


def _refusal(name: str, priority: int, exc: OSError) -> ValueError:
    return ValueError(
        f'{name}: the OS refused SCHED_FIFO priority {priority} ({exc.strerror}); allow it '
        f'with an rtprio limit of at least {priority} (ulimit -r, /etc/security/limits.conf) '
        f'or CAP_SYS_NICE, or set {name} to 0')


def realtime_refusal(priority: int, name: str = 'realtime_priority') -> str:
    """
    Tell whether :func:`set_realtime_priority` would be refused, changing no running thread.

    It tries on a thread of its own that ends at once.

    :return: '' if allowed, else the error :func:`set_realtime_priority` would raise.
    """
    try:
        value = _check_priority(priority, name)
    except ValueError as exc:
        return str(exc)
    found: List[str] = []

    def attempt() -> None:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(value))  # this thread
        except OSError as exc:
            found.append(str(_refusal(name, value, exc)))

    probe = threading.Thread(target=attempt)
    probe.start()
    probe.join()
    return found[0] if found else ''


def set_realtime_priority(priority: int, name: str = 'realtime_priority') -> int:
    """
    Run every thread of this process, and so those they start later, under SCHED_FIFO.

    Threads started before the call (DDS, onnxruntime) are set one by one through
    ``/proc/self/task``; new threads inherit the policy of the thread that starts them.
    The kernel's real-time throttling (``sched_rt_runtime_us``, 95 % by default) still
    leaves the rest of the machine a share should a thread spin.

    :param priority: 1 (lowest) ... 99 (``sched_get_priority_max``).
    :param name: the parameter named in errors.
    :return: the number of threads set.
    :raises ValueError: naming ``name``, for a priority out of range, an OS without
        SCHED_FIFO, or when the OS refuses it (the message says how to allow it).
    """
    value = _check_priority(priority, name)

    def apply(tid: int) -> None:
        os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(value))

    try:
        return _each_thread(apply)
    except PermissionError as exc:  # the first thread already: all have the same rights
        raise _refusal(name, value, exc) from None
