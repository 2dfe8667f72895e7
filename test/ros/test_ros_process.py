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

"""The shared spin loop: it delivers messages, ends on its future, its time and shutdown."""

import os
import subprocess
import sys
import time

import pytest
import rclpy
from rclpy.task import Future
from sensor_msgs.msg import JointState
from stewart_fk_node.ros.cli import EXECUTORS
from stewart_fk_node.ros.process import (apply_dds_profile, choose_dds_profile, DDS_PROFILE,
                                         make_executor, PROFILE_VARIABLE, spin_until)


@pytest.fixture
def context(ros_domain_id):
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain_id)
    yield context
    rclpy.try_shutdown(context=context)


@pytest.mark.timing
@pytest.mark.parametrize('kind', EXECUTORS)
def test_spin_until_delivers_and_ends_on_its_future(context, kind):
    executor = make_executor(kind, context)
    node = rclpy.create_node('spin_probe', context=context)
    executor.add_node(node)
    got = []
    done = Future()

    def on_message(msg):
        got.append(msg)
        if len(got) == 5:
            done.set_result(True)

    node.create_subscription(JointState, 'spin_probe', on_message, 10)
    pub = node.create_publisher(JointState, 'spin_probe', 10)
    timer = node.create_timer(0.02, lambda: pub.publish(JointState()))
    start = time.monotonic()
    spin_until(executor, done, seconds=20.0)
    assert done.done() and len(got) == 5
    assert time.monotonic() - start < 10.0
    node.destroy_timer(timer)
    # Without a future: it returns once its time is up.
    start = time.monotonic()
    spin_until(executor, seconds=0.3)
    assert 0.25 < time.monotonic() - start < 3.0
    executor.shutdown()
    node.destroy_node()


@pytest.mark.timing
def test_spin_until_returns_on_shutdown(context):
    executor = make_executor('events', context)
    node = rclpy.create_node('spin_probe', context=context)
    executor.add_node(node)
    node.create_timer(0.2, lambda: context.try_shutdown())
    start = time.monotonic()
    spin_until(executor, seconds=20.0)
    assert time.monotonic() - start < 5.0
    executor.shutdown()
    node.destroy_node()


def test_the_dds_profile_is_a_file_fast_dds_can_read():
    import xml.etree.ElementTree as ET
    root = ET.parse(DDS_PROFILE).getroot()
    ns = '{http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles}'
    writer = root.find(f'{ns}profiles/{ns}data_writer')
    assert writer.get('is_default_profile') == 'true'
    nanosec = writer.find(f'{ns}times/{ns}nackSupressionDuration/{ns}nanosec')
    assert int(nanosec.text) == 10_000_000


def test_the_dds_profile_applies_only_where_it_overrides_nothing(tmp_path):
    cwd = str(tmp_path)
    assert choose_dds_profile({}, cwd)[0] == DDS_PROFILE
    for rmw in ('rmw_fastrtps_cpp', 'rmw_fastrtps_dynamic_cpp'):
        assert choose_dds_profile({'RMW_IMPLEMENTATION': rmw}, cwd)[0] == DDS_PROFILE
    path, note = choose_dds_profile({'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'}, cwd)
    assert path is None and 'rmw_cyclonedds_cpp' in note
    for variable in ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE',
                     'RMW_FASTRTPS_USE_QOS_FROM_XML'):
        path, note = choose_dds_profile({variable: '/etc/mine.xml'}, cwd)
        assert path is None and variable in note
    path, note = choose_dds_profile({}, cwd, enabled=False)
    assert path is None and '--no-dds-profile' in note
    # A process it started (the demo's node) inherits it, and says so.
    path, note = choose_dds_profile({PROFILE_VARIABLE: DDS_PROFILE}, cwd)
    assert path is None and 'inherited' in note and DDS_PROFILE in note
    # Fast DDS also loads a default-named file from the working directory: that one stands.
    (tmp_path / 'DEFAULT_FASTRTPS_PROFILES.xml').write_text('<dds/>')
    path, note = choose_dds_profile({}, cwd)
    assert path is None and 'DEFAULT_FASTRTPS_PROFILES.xml' in note
    # A broken installation without the file: nothing exported, and the log says why.
    missing = str(tmp_path / 'gone' / 'fastdds_profile.xml')
    path, note = choose_dds_profile({}, str(tmp_path / 'gone'), profile=missing)
    assert path is None and 'missing' in note and missing in note


def test_apply_dds_profile_exports_the_variable(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    for variable in ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE',
                     'RMW_FASTRTPS_USE_QOS_FROM_XML', 'RMW_IMPLEMENTATION'):
        # Set first, so that monkeypatch restores the variable as it was (absent too):
        # the profile exported below must not leak into later tests' subprocesses.
        monkeypatch.setenv(variable, '')
        monkeypatch.delenv(variable)
    apply_dds_profile(enabled=False)
    assert PROFILE_VARIABLE not in os.environ
    assert DDS_PROFILE in apply_dds_profile()
    assert os.environ[PROFILE_VARIABLE] == DDS_PROFILE


def test_no_dds_profile_drops_the_bundled_one_inherited_but_not_the_users(monkeypatch):
    monkeypatch.setenv(PROFILE_VARIABLE, DDS_PROFILE)  # exported by a parent of ours
    assert 'not applied (--no-dds-profile)' in apply_dds_profile(enabled=False)
    assert PROFILE_VARIABLE not in os.environ
    monkeypatch.setenv(PROFILE_VARIABLE, '/etc/mine.xml')  # the user's
    apply_dds_profile(enabled=False)
    assert os.environ[PROFILE_VARIABLE] == '/etc/mine.xml'


@pytest.mark.timing
@pytest.mark.parametrize('kind', EXECUTORS)
def test_spin_until_ends_quietly_whenever_the_context_shuts_down(ros_domain_id, kind):
    # SIGINT / SIGTERM shut the context down at any moment, also between the loop's ok()
    # and the default executor's next wait set, where rclpy raised RCLError once in the
    # bench's relay (a traceback at exit). A shutdown at random moments, 40 times: it
    # returns each time (the race itself is too narrow to hit on purpose here).
    import random
    import threading
    rng = random.Random(3)
    for _ in range(40):
        context = rclpy.Context()
        rclpy.init(context=context, domain_id=ros_domain_id)
        executor = make_executor(kind, context)
        node = rclpy.create_node('spin_probe', context=context)
        executor.add_node(node)
        node.create_timer(0.0005, lambda: None)  # keep the executor waking
        stopper = threading.Timer(rng.uniform(0.0, 0.005), context.try_shutdown)
        stopper.start()
        start = time.monotonic()
        spin_until(executor, seconds=10.0)  # must return, not raise
        assert time.monotonic() - start < 5.0  # it ended on the shutdown, not the time
        assert not context.ok()
        stopper.join()
        executor.shutdown()
        node.destroy_node()


_SIGINT_UNDER_LOAD = """
import os, signal, sys, threading, time
import rclpy
from sensor_msgs.msg import JointState
from stewart_fk_node.ros.process import make_executor, quiet_sigint, spin_until

interrupted = quiet_sigint('sigint_probe', repeat_window_s=2.0)
rclpy.init()
node = rclpy.create_node('sigint_probe')
pub = node.create_publisher(JointState, 'probe', 10)
got = []
node.create_subscription(JointState, 'probe', got.append, 10)
node.create_timer(0.0005, lambda: pub.publish(JointState(position=[1.0] * 6)))
executor = make_executor(sys.argv[1])
executor.add_node(node)
threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT)).start()
start = time.monotonic()
spin_until(executor, seconds=20.0)  # a KeyboardInterrupt would end the script with 1
print(interrupted(), rclpy.ok(), len(got) > 100, time.monotonic() - start < 5.0)
os.kill(os.getpid(), signal.SIGINT)  # within the window: ros2 launch's forwarded SIGINT
time.sleep(0.2)
print('same-request', flush=True)
time.sleep(max(0.0, start + 1.0 + 2.5 - time.monotonic()))
os.kill(os.getpid(), signal.SIGINT)  # later: a process that does not stop is ended
time.sleep(5.0)
print('not-ended')
"""


@pytest.mark.timing
@pytest.mark.slow
@pytest.mark.parametrize('kind', EXECUTORS)
def test_ctrl_c_shuts_down_the_spin_without_a_keyboard_interrupt(ros_domain_id, kind):
    done = subprocess.run([sys.executable, '-c', _SIGINT_UNDER_LOAD, kind], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 130, done.stderr[-2000:]
    assert done.stdout.split() == ['True', 'False', 'True', 'True', 'same-request'], \
        done.stdout
    assert 'sigint_probe: interrupted again while stopping: exiting now' in done.stderr
    assert 'Traceback' not in done.stderr


_SIGINT_BEFORE_INIT = """
import os, signal, sys, time
import rclpy
from stewart_fk_node.ros import process as ros_process

init = rclpy.init


def late_init(*args, **kwargs):
    os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C while rclpy starts: no context yet
    time.sleep(0.2)
    init(*args, **kwargs)


rclpy.init = late_init
start = time.monotonic()
code = ros_process.run_node('probe', 'probe', lambda: rclpy.create_node('sigint_probe'), ['probe'])
print(code, time.monotonic() - start < 10.0)
"""


@pytest.mark.timing
@pytest.mark.slow
def test_ctrl_c_before_rclpy_init_still_ends_the_node(ros_domain_id):
    done = subprocess.run([sys.executable, '-c', _SIGINT_BEFORE_INIT], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ['0', 'True'], done.stdout + done.stderr[-2000:]


_TEARDOWN_HANGS = """
import sys, time
import rclpy
from rclpy.node import Node
from stewart_fk_node.ros import process as ros_process


class Stuck(Node):
    def __init__(self):
        super().__init__('teardown_probe')
        self.create_timer(0.2, lambda: self.context.try_shutdown())  # as a Ctrl-C would

    def destroy_node(self):
        time.sleep(120)  # the middleware's teardown that never returns


start = time.monotonic()
sys.exit(ros_process.run_node('probe', 'probe', Stuck, ['probe', '--executor', sys.argv[1]]))
"""


@pytest.mark.timing
@pytest.mark.slow
@pytest.mark.parametrize('kind', EXECUTORS)
def test_a_teardown_that_never_returns_still_ends_the_process(ros_domain_id, kind):
    start = time.monotonic()
    done = subprocess.run([sys.executable, '-c', _TEARDOWN_HANGS, kind], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0, done.stderr[-2000:]
    assert time.monotonic() - start < 30.0
    lines = done.stderr.strip().splitlines()
    assert lines[-1] == ('probe: the middleware did not finish tearing the node down in 3 s: '
                         'exiting without it')
    assert 'Traceback' not in done.stderr
