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
Transitions and shutdown while inputs are in flight, as a user meets them.

The installed node in its own process under a 2 kHz simulated driver (another process): many
deactivate/activate cycles through ``~/change_state`` on each executor the node offers, and
many Ctrl-Cs (SIGINT). The node must answer every transition, stay alive, end with exit 0 on
SIGINT and never print a FATAL line or a traceback.
"""

import contextlib
import os
import signal
import subprocess
import sys
import tempfile
import time

from geometry_msgs.msg import PoseStamped
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetState
import pytest

pytestmark = pytest.mark.slow

BIN = os.path.join(sys.prefix, 'lib', 'stewart_fk_node')
INPUT_RATE_HZ = 2000.0
CYCLES = 200
SIGINTS = 50
# Nodes stopped at once in the SIGINT test: each start loads the solver for a second or two.
AT_ONCE = 2
# Stops allowed to end by the teardown deadline (a hang inside rclpy's teardown, bounded).
MAX_FORCED = 2


@contextlib.contextmanager
def _process(name, *args):
    """Run an installed executable, its stderr in a file; kill it if left running."""
    err = tempfile.TemporaryFile(mode='w+')
    proc = subprocess.Popen([os.path.join(BIN, name), *args], stdout=subprocess.DEVNULL,
                            stderr=err, text=True)
    proc.err = err
    try:
        yield proc
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        err.close()


def _stderr(proc):
    proc.err.seek(0)
    return proc.err.read()


def _bad_lines(text):
    return [line for line in text.splitlines() if 'FATAL' in line or 'Traceback' in line]


def _driver():
    return _process('stewart_fk_sim', '--ros-args', '-p', f'rate:={INPUT_RATE_HZ}')


def _call(graph, node, service_type, name, request, timeout=10.0):
    client = graph.probe.create_client(service_type, f'stewart_fk_node/{name}')
    try:
        assert client.wait_for_service(timeout_sec=timeout), f'no {name} service'
        future = client.call_async(request)
        assert graph.spin_until(future.done, timeout=timeout), \
            f'{name} did not answer; the node said: {_stderr(node)}'
        return future.result()
    finally:
        graph.probe.destroy_client(client)


def _change(graph, node, transition):
    return _call(graph, node, ChangeState, 'change_state',
                 ChangeState.Request(transition=Transition(id=transition))).success


def _state(graph, node):
    return _call(graph, node, GetState, 'get_state', GetState.Request()).current_state.id


@pytest.mark.parametrize('executor', ['events', 'single'])
def test_deactivate_and_activate_with_inputs_in_flight(graph, executor):
    poses = graph.collect(PoseStamped, 'platform_pose', qos=10)
    with _driver() as driver, _process('stewart_fk_node', '--lifecycle', '--executor',
                                       executor) as node:
        assert _change(graph, node, Transition.TRANSITION_CONFIGURE)
        assert _change(graph, node, Transition.TRANSITION_ACTIVATE)
        assert graph.spin_until(lambda: poses, timeout=30.0), _stderr(node)
        for cycle in range(CYCLES):
            assert _change(graph, node, Transition.TRANSITION_DEACTIVATE), \
                (cycle, _stderr(node))
            assert _change(graph, node, Transition.TRANSITION_ACTIVATE), (cycle, _stderr(node))
            assert node.poll() is None, (cycle, _stderr(node))
        assert _state(graph, node) == State.PRIMARY_STATE_ACTIVE
        before = len(poses)
        assert graph.spin_until(lambda: len(poses) > before, timeout=10.0)  # still solving
        assert driver.poll() is None
        node.send_signal(signal.SIGINT)
        assert node.wait(timeout=20) == 0, _stderr(node)
        assert _bad_lines(_stderr(node)) == []


def _listening(proc):
    return 'listening on' in _stderr(proc)


def test_ctrl_c_with_inputs_in_flight_is_quiet(ros_domain_id):
    codes, bad, forced = [], [], []
    with _driver() as driver:
        for first in range(0, SIGINTS, AT_ONCE):
            with contextlib.ExitStack() as stack:
                nodes = [stack.enter_context(_process('stewart_fk_node'))
                         for _ in range(min(AT_ONCE, SIGINTS - first))]
                deadline = time.monotonic() + 60.0
                while not all(map(_listening, nodes)) and time.monotonic() < deadline:
                    time.sleep(0.05)
                assert all(map(_listening, nodes)), [_stderr(n) for n in nodes]
                time.sleep(0.2)  # inputs flowing: a callback is in flight at most moments
                for node in nodes:
                    node.send_signal(signal.SIGINT)
                for node in nodes:
                    codes.append(node.wait(timeout=20))
                    bad += _bad_lines(_stderr(node))
                    if codes[-1] != 0:
                        forced.append(_stderr(node)[-3000:])
            assert driver.poll() is None
    assert bad == [] and len(codes) == SIGINTS
    # Rarely (about 1 stop in 100 to 300 here) rclpy's node teardown never returns: the node
    # then ends within run_node's teardown deadline, saying so (docs/design.md). Such stops
    # stay rare and each says why; every other stop is clean.
    assert codes.count(0) >= SIGINTS - MAX_FORCED, forced
    assert all('did not finish tearing the node down' in text or 'Timeout (' in text
               for text in forced), forced
