"""pin_process: every thread of the process bound to the chosen CPUs, bad choices refused."""

import json
import subprocess
import sys
import textwrap

import pytest
from stewart_fk_node.affinity import available_cpus, pin_process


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
        from stewart_fk_node.affinity import pin_process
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
