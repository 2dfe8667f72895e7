"""
Bind every thread of this process to chosen CPUs (the node's ``cpu_affinity``).

At 500 Hz each message crosses three threads of the node's process (the DDS receive thread,
the executor thread, the DDS event thread) and its CPU time is mostly those hand-offs. A
hand-off to a thread that sleeps on another CPU costs an inter-processor interrupt; on one CPU
it is a plain switch: the node took 3.0-4.2 points of a core less this way at 500 Hz
(README, "The node under load"). Like ros2_control's ``cpu_affinity``, this is off unless
asked for: the chosen CPU must have room for the node (at 2 kHz its worst stalls grew).
"""

from __future__ import annotations

import os
from typing import List, Sequence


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
    wanted = [int(cpu) for cpu in cpus]
    if not wanted:
        raise ValueError(f'{name}: expected at least one CPU')
    if min(wanted) < 0 or len(set(wanted)) != len(wanted):
        raise ValueError(f'{name}: CPUs must be distinct numbers >= 0, got {wanted}')
    if not hasattr(os, 'sched_setaffinity') or not os.path.isdir('/proc/self/task'):
        raise ValueError(f'{name}: binding threads to CPUs needs Linux')
    allowed = available_cpus()
    missing = sorted(set(wanted) - set(allowed))
    if missing:
        raise ValueError(f'{name}: CPU {missing} not available to this process (it may run '
                         f'on {allowed})')
    bound = 0
    for entry in os.listdir('/proc/self/task'):
        try:
            os.sched_setaffinity(int(entry), wanted)
        except ProcessLookupError:
            continue  # the thread ended meanwhile
        bound += 1
    return bound
