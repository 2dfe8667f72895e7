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

"""The process's threads: bound to chosen CPUs or run SCHED_FIFO; bad choices refused."""

import json
import os
import subprocess
import sys
import textwrap

import pytest
from sched_rights import without_realtime_rights
from stewart_fk_node.ros.threads import (available_cpus, pin_process, realtime_refusal,
                                         set_realtime_priority)


@pytest.mark.parametrize('cpus, message', [
    ([], 'at least one CPU'),
    ([-1], 'distinct numbers >= 0'),
    ([0, 0], 'distinct numbers >= 0'),
    ([4096], 'not available to this process'),
])
def test_bad_cpus_are_refused_naming_the_parameter(cpus, message):
    with pytest.raises(ValueError, match=message) as caught:
        pin_process(cpus, 'cpu_affinity')
    assert str(caught.value).startswith('cpu_affinity: ')


def test_every_thread_is_bound_also_those_started_later():
    # In a child process: binding the test runner itself would slow every later test.
    cpu = available_cpus()[-1]
    script = textwrap.dedent(f"""
        import json, os, threading
        from stewart_fk_node.ros.threads import pin_process
        stop = threading.Event()
        before = [threading.Thread(target=stop.wait) for _ in range(3)]
        for thread in before:
            thread.start()
        bound = pin_process([{cpu}])
        seen = []
        after = threading.Thread(target=lambda: seen.append(os.sched_getaffinity(0)))
        after.start()
        after.join()
        masks = {{tid: os.sched_getaffinity(int(tid)) for tid in os.listdir('/proc/self/task')}}
        stop.set()
        print(json.dumps({{'bound': bound, 'masks': sorted(map(sorted, masks.values())),
                          'later': sorted(seen[0])}}))
    """)
    done = subprocess.run([sys.executable, '-c', script], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    found = json.loads(done.stdout)
    assert found['bound'] >= 4  # the main thread and the three started before
    assert found['masks'] == [[cpu]] * len(found['masks']) and len(found['masks']) >= 4
    assert found['later'] == [cpu]


@pytest.mark.parametrize('priority', [0, -1, 100])
def test_priorities_out_of_range_are_refused_naming_the_parameter(priority):
    message = f'realtime_priority: SCHED_FIFO priorities are 1 ... 99, got {priority}'
    with pytest.raises(ValueError) as caught:
        set_realtime_priority(priority)
    assert str(caught.value) == message
    assert realtime_refusal(priority) == message


_FIFO_SCRIPT = textwrap.dedent("""
    import json, os, sys, threading
    from stewart_fk_node.ros.threads import realtime_refusal, set_realtime_priority
    stop = threading.Event()
    # daemon: an exception below must not leave the interpreter waiting for them at exit
    before = [threading.Thread(target=stop.wait, daemon=True) for _ in range(3)]
    for thread in before:
        thread.start()
    refusal = realtime_refusal(7)

    def policies():
        # A thread that has just ended (the probe, ``after``) can still be listed for a
        # moment: skip it, as set_realtime_priority does.
        found = []
        for tid in os.listdir('/proc/self/task'):
            try:
                found.append((os.sched_getscheduler(int(tid)),
                              os.sched_getparam(int(tid)).sched_priority))
            except ProcessLookupError:
                continue
        return sorted(found)
    untouched = policies()
    try:
        count, error = set_realtime_priority(7), ''
    except ValueError as exc:
        count, error = 0, str(exc)
    seen = []
    after = threading.Thread(target=lambda: seen.append(os.sched_getscheduler(0)))
    after.start()
    after.join()
    found = policies()
    stop.set()
    print(json.dumps({'refusal': refusal, 'error': error, 'count': count,
                      'untouched': untouched, 'policies': found, 'later': seen[0]}))
""")


def _fifo_child(preexec_fn=None):
    # In a child process: the test runner's own threads stay as they are.
    done = subprocess.run([sys.executable, '-c', _FIFO_SCRIPT], capture_output=True,
                          text=True, timeout=60, preexec_fn=preexec_fn)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def test_every_thread_runs_fifo_also_those_started_later():
    found = _fifo_child()
    if found['refusal']:
        pytest.skip(f"this OS refuses real-time scheduling here: {found['refusal']}")
    assert found['count'] >= 4 and not found['error']  # main thread and the three before
    assert all(policy == [os.SCHED_OTHER, 0] for policy in found['untouched'])  # the probe
    assert found['policies'] == [[os.SCHED_FIFO, 7]] * len(found['policies'])
    assert found['later'] == os.SCHED_FIFO


def test_a_refused_priority_says_how_to_allow_it_and_changes_nothing():
    found = _fifo_child(without_realtime_rights)
    assert found['error'] == found['refusal']
    assert found['error'].startswith('realtime_priority: the OS refused SCHED_FIFO priority 7')
    assert 'ulimit -r' in found['error'] and 'CAP_SYS_NICE' in found['error']
    assert found['count'] == 0
    # Nothing changed. Compared as sets: a thread that just ended (the refusal's probe,
    # ``after``) may be listed in one of the two snapshots and not the other.
    assert {tuple(p) for p in found['policies']} == {tuple(p) for p in found['untouched']} \
        == {(os.SCHED_OTHER, 0)}
    assert found['later'] == os.SCHED_OTHER
