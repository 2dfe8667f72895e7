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

"""The installed executables: --help, and the node as a subprocess with a --params-file."""

import contextlib
import importlib.util
import os
import re
import signal
import subprocess
import sys
import time

from bad_configs import for_door, NODE, parameter_of, refused_parameter
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped
import numpy as np
from package_info import executables, ROOT
import pytest
from ros_harness import joint_state, pose_vector, values
from sched_rights import without_realtime_rights
from stewart_fk_node.core import inverse_kinematics, paper_preset
from stewart_fk_node.ros.process import DDS_PROFILE
from stewart_fk_node.ros.threads import available_cpus, realtime_refusal

# Seconds each, several processes: `make test-fast` leaves these out.
pytestmark = pytest.mark.slow


PACKAGE_DIR = ROOT / 'stewart_fk_node'
# setup.cfg installs the scripts to <prefix>/lib/stewart_fk_node: what `ros2 run` executes.
BIN = os.path.join(sys.prefix, 'lib', 'stewart_fk_node')
EXECUTABLES = sorted(executables())


def executable(name):
    path = os.path.join(BIN, name)
    assert os.access(path, os.X_OK), f'{name} is not installed in {BIN}'
    return path


@pytest.mark.parametrize('name', EXECUTABLES)
def test_help(name):
    done = subprocess.run([executable(name), '--help'], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    assert name in done.stdout and 'usage' in done.stdout.lower()


# What --help must not wait for: the ONNX runtime, ROS, plotting, fitting, bags, dask.
HEAVY = ('onnxruntime', 'rclpy', 'matplotlib', 'scipy', 'rosbags', 'dask')
_HELP_PROBE = """
import sys
from {module} import {function} as main
sys.argv = [{name!r}, '--help']
try:
    main()
except SystemExit:
    pass
print('loaded:', *[m for m in {heavy!r} if m in sys.modules])
"""


@pytest.mark.parametrize('name', EXECUTABLES)
def test_help_answers_before_anything_heavy_loads(name):
    module, function = executables()[name].split(':')
    done = subprocess.run([sys.executable, '-c', _HELP_PROBE.format(
        module=module, function=function, name=name, heavy=HEAVY)], capture_output=True,
        text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    *shown, loaded = done.stdout.rstrip('\n').split('\n')
    assert name in '\n'.join(shown) and 'usage' in shown[0].lower(), done.stdout
    assert loaded == 'loaded:', loaded


_NO_JIT_PROBE = """
import importlib, pkgutil, sys
import stewart_fk_node
for info in pkgutil.walk_packages(stewart_fk_node.__path__, 'stewart_fk_node.'):
    importlib.import_module(info.name)
print(*[m for m in ('numba', 'llvmlite') if m in sys.modules])
"""


def test_no_module_of_any_executable_imports_numba_or_llvmlite():
    # The solver is C compiled when the package is built: no JIT compiler at run time.
    done = subprocess.run([sys.executable, '-c', _NO_JIT_PROBE], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == ''
    pattern = re.compile(r'^\s*(import|from)\s+(numba|llvmlite)\b', re.M)
    sources = [p for p in PACKAGE_DIR.rglob('*') if p.suffix in ('.py', '.pyx', '.pxd')
               and pattern.search(p.read_text())]
    assert sources == []


def _params_file(tmp_path, body):
    path = tmp_path / 'params.yaml'
    path.write_text('stewart_fk_node:\n  ros__parameters:\n' + body)
    return str(path)


@contextlib.contextmanager
def _node_process(params_file, options=(), preexec_fn=None, extra_ros_args=()):
    """Run the installed node; kill it if the test leaves it running."""
    proc = subprocess.Popen([executable('stewart_fk_node'), *options, '--ros-args',
                             '--params-file', params_file, *extra_ros_args],
                            stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, preexec_fn=preexec_fn)
    try:
        yield proc
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()


def _stop(proc, sig):
    """Send ``sig``; the node must end cleanly: exit 0, no traceback."""
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=20)
    assert proc.returncode == 0, err
    assert 'Traceback' not in err


def test_node_subprocess_with_params_file(graph, tmp_path):
    names = ['a', 'b', 'c', 'd', 'e', 'f']
    params = _params_file(tmp_path, "    frame_id: 'rig'\n"
                          f'    joint_names: {names}\n'
                          '    solver.tolerance: 1.0e-10\n')
    with _node_process(params) as proc:
        poses = graph.poses()
        pub = graph.publisher()
        graph.wait_for_subscriber(pub, timeout=20.0)
        pose = np.array([-0.04, 0.03, -0.02, 0.05, 0.02, 0.25])
        disp = inverse_kinematics(paper_preset(), pose)
        order = [5, 4, 3, 2, 1, 0]
        msg = joint_state([names[i] for i in order], disp[order], sec=7)
        assert graph.publish_until(pub, msg, lambda: poses, timeout=15.0), proc.stderr
        assert poses[0].header.frame_id == 'rig' and poses[0].header.stamp.sec == 7
        np.testing.assert_allclose(pose_vector(poses[0]), pose, atol=1e-8)
        _stop(proc, signal.SIGINT)


def _allowed_cpus(pid):
    """Return {thread id: its Cpus_allowed_list} for every thread of ``pid``."""
    masks = {}
    for tid in os.listdir(f'/proc/{pid}/task'):
        with open(f'/proc/{pid}/task/{tid}/status') as handle:
            for line in handle:
                if line.startswith('Cpus_allowed_list:'):
                    masks[tid] = line.split(':', 1)[1].strip()
    return masks


def _answer_one_input(graph):
    """Publish one input until the node answers: by then all its threads run."""
    poses = graph.poses()
    pub = graph.publisher()
    graph.wait_for_subscriber(pub, timeout=20.0)
    disp = inverse_kinematics(paper_preset(), np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.2]))
    msg = joint_state([f'leg_{i + 1}' for i in range(6)], disp)
    assert graph.publish_until(pub, msg, lambda: poses, timeout=15.0)


def test_node_subprocess_binds_all_its_threads_with_cpu_affinity(graph, tmp_path):
    cpu = available_cpus()[-1]
    with _node_process(_params_file(tmp_path, f'    cpu_affinity: [{cpu}]\n')) as proc:
        _answer_one_input(graph)
        masks = _allowed_cpus(proc.pid)  # every thread is running by now: DDS, executor
        assert len(masks) > 3 and set(masks.values()) == {str(cpu)}, masks
        _stop(proc, signal.SIGINT)


def _policies(pid):
    """Return {thread id: (scheduling policy, priority)} for every thread of ``pid``."""
    return {tid: (os.sched_getscheduler(int(tid)), os.sched_getparam(int(tid)).sched_priority)
            for tid in os.listdir(f'/proc/{pid}/task')}


def test_node_subprocess_runs_all_its_threads_fifo_with_realtime_priority(graph, tmp_path):
    refusal = realtime_refusal(5)
    if refusal:
        pytest.skip(f'this OS refuses real-time scheduling here: {refusal}')
    with _node_process(_params_file(tmp_path, '    realtime_priority: 5\n')) as proc:
        _answer_one_input(graph)
        policies = _policies(proc.pid)  # every thread is running by now: DDS, executor
        assert len(policies) > 3 and set(policies.values()) == {(os.SCHED_FIFO, 5)}, policies
        _stop(proc, signal.SIGINT)


def test_node_subprocess_sigterm_and_diagnostics(graph, tmp_path):
    with _node_process(_params_file(tmp_path, '    diagnostics.period: 0.2\n')) as proc:
        diagnostics = graph.collect(DiagnosticArray, '/diagnostics')
        assert graph.spin_until(lambda: diagnostics, timeout=20.0)
        _stop(proc, signal.SIGTERM)


@pytest.mark.parametrize('body, message', for_door(NODE))
def test_bad_configuration_stops_the_node_with_a_clear_error(tmp_path, body, message,
                                                             ros_domain_id):
    # The node runs without the right to real-time scheduling, as most accounts do.
    with _node_process(_params_file(tmp_path, body), preexec_fn=without_realtime_rights) as proc:
        out, err = proc.communicate(timeout=30)
    assert proc.returncode != 0
    assert message in err
    assert refused_parameter(err) == parameter_of(body), err
    assert 'Traceback' not in err


@pytest.mark.parametrize('systems, message', [
    ('relay_raw,nodes', "unknown ['nodes']"),
    (',', 'unknown (none given)'),
])
def test_bench_refuses_systems_it_does_not_know(systems, message):
    done = subprocess.run([executable('stewart_fk_bench'), '--node', '--systems', systems],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert f'--systems: {message}; the keys are relay_raw, relay_raw_pinned' in done.stderr


@contextlib.contextmanager
def _driver(graph, rate, seconds):
    """Run the load bench's driver; the body runs while it publishes, the end waits for it."""
    driver = subprocess.Popen([sys.executable, '-m', 'stewart_fk_node.ros.load_rig', 'driver',
                               '--rate', str(rate), '--seconds', str(seconds), '--settle',
                               '1'], stdout=subprocess.PIPE, text=True)
    try:
        driver.stdout.readline()  # publishing from now on
        yield driver
        assert graph.spin_until(lambda: driver.poll() is not None, timeout=20.0)
    finally:
        if driver.poll() is None:
            driver.kill()
        driver.communicate()


def test_inputs_the_transport_drops_during_a_stall_are_counted_as_lost(graph, tmp_path):
    # Stopped for 0.8 s at 1 kHz: 800 inputs, more than Fast DDS's shared-memory port holds
    # (512). What it drops never reaches the node, whose diagnostics must still account for
    # every input sent: taken or lost, and a WARN saying so.
    params = _params_file(tmp_path, '    diagnostics.period: 0.5\n')
    with _node_process(params) as proc:
        diagnostics = graph.collect(DiagnosticArray, '/diagnostics')
        assert graph.spin_until(lambda: diagnostics, timeout=20.0)  # the node is up
        with _driver(graph, rate=1000, seconds=3):
            graph.spin_for(1.0)
            proc.send_signal(signal.SIGSTOP)
            time.sleep(0.8)
            proc.send_signal(signal.SIGCONT)
        graph.spin_for(1.5)  # two more periods
        _stop(proc, signal.SIGINT)
    statuses = [d.status[0] for d in diagnostics]
    taken = sum(int(values(s)['inputs']) for s in statuses)
    lost = sum(int(values(s)['inputs_lost']) for s in statuses)
    assert lost > 0 and taken + lost == 3000, (taken, lost)
    assert any(s.level == DiagnosticStatus.WARN and 'inputs lost' in s.message
               for s in statuses)


def _voluntary_switches(pid, thread_prefix):
    """Return how often the threads of ``pid`` named ``thread_prefix``* went to sleep."""
    total = 0
    for tid in os.listdir(f'/proc/{pid}/task'):
        with open(f'/proc/{pid}/task/{tid}/comm') as handle:
            if not handle.read().startswith(thread_prefix):
                continue
        with open(f'/proc/{pid}/task/{tid}/status') as handle:
            total += sum(int(line.split()[1]) for line in handle
                         if line.startswith('voluntary_ctxt_switches:'))
    return total


def _event_thread_wakeups_per_pose(graph, tmp_path, options):
    """Drive the installed node at 500 Hz for 2 s; its DDS event thread's wake-ups per pose."""
    params = _params_file(tmp_path, '    diagnostics.period: 1.0\n')
    with _node_process(params, options) as proc:
        poses = graph.collect(PoseStamped, 'platform_pose', qos=1000)  # reliable
        diagnostics = graph.collect(DiagnosticArray, '/diagnostics')
        assert graph.spin_until(lambda: diagnostics, timeout=20.0)  # the node is up
        with _driver(graph, rate=500, seconds=2):
            graph.spin_for(0.2)
            before, count = _voluntary_switches(proc.pid, 'dds.ev'), len(poses)
            graph.spin_for(1.5)
            after, answered = _voluntary_switches(proc.pid, 'dds.ev'), len(poses) - count
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=20)
    assert proc.returncode == 0 and 'XMLPARSER' not in err, err
    assert answered > 300, answered
    return (after - before) / answered, err


def test_the_bundled_dds_profile_is_applied_and_spares_the_event_thread(graph, tmp_path):
    # Counted, not timed: with Fast DDS's default zero NACK suppression its event thread
    # wakes ~2.5 times per published pose (a reliable subscriber here), with the profile's
    # 10 ms a few times per 10 ms.
    with_profile, log = _event_thread_wakeups_per_pose(graph, tmp_path, ())
    assert f'DDS profile: {DDS_PROFILE}' in log
    without, log = _event_thread_wakeups_per_pose(graph, tmp_path, ('--no-dds-profile',))
    assert 'DDS profile: not applied (--no-dds-profile)' in log
    assert with_profile < 1.0 and with_profile < 0.5 * without, (with_profile, without)


def _wait_for_line(proc, text, timeout=30.0):
    """Read the process's stderr until a line holds ``text``; return the lines read."""
    lines = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = proc.stderr.readline()
        if not line:
            break
        lines.append(line)
        if text in line:
            return lines
    raise AssertionError(f'no line with {text!r} in {lines}')


def test_the_node_logs_its_resolved_topics_and_qos_at_start(ros_domain_id, tmp_path):
    with _node_process(_params_file(tmp_path, "    frame_id: 'rig'\n"),
                       extra_ros_args=['-r', '__ns:=/robot1',
                                       '-r', 'joint_states:=/hw/joint_states']) as proc:
        lines = _wait_for_line(proc, 'listening on')
        assert ('listening on /hw/joint_states (best effort, depth 1000), publishing '
                '/robot1/platform_pose, ') in lines[-1]
        tf_off = any('TF off: tf2_msgs is not installed here' in line for line in lines)
        assert tf_off == (importlib.util.find_spec('tf2_msgs') is None)
        assert '/robot1/stewart_fk_node/solver_stats' in lines[-1]
        _stop(proc, signal.SIGINT)


def test_the_managed_node_starts_unconfigured(graph, tmp_path):
    from lifecycle_msgs.msg import State
    from lifecycle_msgs.srv import GetState
    with _node_process(_params_file(tmp_path, "    frame_id: 'rig'\n"),
                       options=['--lifecycle']) as proc:
        _wait_for_line(proc, 'unconfigured: configure and activate me through '
                             '/stewart_fk_node/change_state')
        client = graph.probe.create_client(GetState, 'stewart_fk_node/get_state')
        assert client.wait_for_service(timeout_sec=20.0)
        future = client.call_async(GetState.Request())
        assert graph.spin_until(future.done)
        assert future.result().current_state.id == State.PRIMARY_STATE_UNCONFIGURED
        assert graph.probe.count_subscribers('/joint_states') == 0
        _stop(proc, signal.SIGINT)
