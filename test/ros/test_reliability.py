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

"""Reliability: fuzzing, stamps out of order, driver stops, parameters at full rate, restart."""

import os
import subprocess
import sys
import threading
import time
from types import SimpleNamespace

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from fuzz import check_live_node, check_pipeline, KINDS
import numpy as np
import pytest
from rcl_interfaces.msg import Parameter as ParameterMsg, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from ros_harness import Harness, joint_state, pose_vector, values
from stewart_fk_node.core import inverse_kinematics, paper_preset
from stewart_fk_node.core.trajectories import sample
from stewart_fk_node.guess.network import load_initial_guess
from stewart_fk_node.params.table import defaults
from stewart_fk_node.pipeline import FKPipeline

# Seconds each, several processes: `make test-fast` leaves these out.
pytestmark = pytest.mark.slow

NAMES = [f'leg_{i + 1}' for i in range(6)]
GEOMETRY = paper_preset()


def _pipeline():
    guess, _ = load_initial_guess('', GEOMETRY)
    return FKPipeline(defaults(), initial_guess=guess)


def test_fuzz_10k_messages_through_the_pipeline():
    report = check_pipeline(_pipeline(), 10_000, 2026)
    assert report.problems == [], report.problems
    assert report.poses > 3000 and report.rejected > 3000
    assert all(report.kinds[kind] > 100 for kind in KINDS)  # every kind was sent
    assert 0 < report.max_residual_m <= 1e-8


def test_fuzz_through_the_live_node(ros_domain_id):
    report = check_live_node(10_000, 7)
    assert report.problems == [], report.problems
    assert report.poses == report.expected_poses > 3000
    assert report.rejected > 3000  # and the node is still here


class _WrongPipeline:
    """A pipeline that publishes what it must not: the checker has to say so."""

    def __init__(self, pose, success=True, message=''):
        self.geometry = GEOMETRY
        self.joint_names = NAMES
        self._cycle = SimpleNamespace(success=success, message=message,
                                      result=SimpleNamespace(pose=pose))
        self.stats = SimpleNamespace(total_rejected=0, total_failures=0)

    def process(self, names, positions, stamp_ns):
        return self._cycle


@pytest.mark.parametrize('pipeline, found', [
    (_WrongPipeline([np.nan] * 6), 'non-finite'),
    (_WrongPipeline(list(GEOMETRY.workspace_max + 0.01)), 'outside the workspace'),
    (_WrongPipeline(list(GEOMETRY.workspace_centre)), 'does not solve its input'),
    (_WrongPipeline(None, success=False), 'not solved'),
])
def test_the_fuzz_checker_reports_what_must_not_be_published(pipeline, found):
    report = check_pipeline(pipeline, 200, 1)
    assert report.problem_count > 0 and any(found in text for text in report.problems)


def test_stamps_backwards_and_repeated_are_solved_and_counted(graph, make_node):
    make_node(**{'diagnostics.period': 0.3})
    poses = graph.poses()
    diagnostics = graph.collect(DiagnosticArray, '/diagnostics')
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    disp, _ = sample('eq23', GEOMETRY, np.arange(0, 0.02, 0.002))
    for sec in (10, 11, 9, 9, 12):  # one backwards, one repeated
        pub.publish(joint_state(NAMES, disp[sec - 9], sec=sec))
        graph.spin_for(0.01)
    assert graph.spin_until(lambda: len(poses) == 5)
    assert [p.header.stamp.sec for p in poses] == [10, 11, 9, 9, 12]

    def warned():
        return any(values(d.status[0]).get('stamps_backwards') == '1'
                   and values(d.status[0]).get('stamps_repeated') == '1'
                   and d.status[0].level == DiagnosticStatus.WARN for d in diagnostics)
    assert graph.spin_until(warned, timeout=5.0)


def test_driver_stops_and_comes_back(graph, make_node):
    make_node(**{'diagnostics.period': 0.2, 'diagnostics.stale_timeout': 0.3})
    poses = graph.poses()
    diagnostics = graph.collect(DiagnosticArray, '/diagnostics')
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    disp, truth = sample('all_axes', GEOMETRY, np.arange(0, 1.0, 0.002))
    for k in range(100):
        pub.publish(joint_state(NAMES, disp[k], sec=k + 1))
        graph.spin_for(0.002)
    assert graph.spin_until(lambda: len(poses) == 100)
    n = len(diagnostics)
    assert graph.spin_until(lambda: any(d.status[0].level == DiagnosticStatus.STALE
                                        for d in diagnostics[n:]), timeout=5.0)
    for k in range(400, 500):  # the platform moved while the driver was away
        pub.publish(joint_state(NAMES, disp[k], sec=k + 1))
        graph.spin_for(0.002)
    assert graph.spin_until(lambda: len(poses) == 200)
    np.testing.assert_allclose(pose_vector(poses[-1]), truth[499], atol=1e-7)
    n = len(diagnostics)
    assert graph.spin_until(lambda: any(d.status[0].level == DiagnosticStatus.OK
                                        for d in diagnostics[n:]), timeout=5.0)


def test_parameter_changes_at_full_rate(graph, make_node):
    node = make_node(**{'input.queue_depth': 1000})
    poses = graph.poses()
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    disp, _ = sample('actuators_1_3', GEOMETRY, np.arange(0, 2.0, 0.002))
    client = graph.probe.create_client(SetParameters, 'stewart_fk_node/set_parameters')
    assert client.wait_for_service(timeout_sec=5.0)
    done = threading.Event()

    def drive():
        start = time.perf_counter()
        for k, row in enumerate(disp):
            delay = start + k * 0.002 - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
            pub.publish(joint_state(NAMES, row, sec=k + 1))
        done.set()

    thread = threading.Thread(target=drive)
    thread.start()
    futures = []
    k = 0
    while not done.is_set():
        value = (1e-5, 1e-3, 1e-4)[k % 3]
        request = SetParameters.Request(parameters=[ParameterMsg(
            name='solver.threshold', value=ParameterValue(
                type=ParameterType.PARAMETER_DOUBLE, double_value=value))])
        futures.append(client.call_async(request))
        graph.spin_for(0.05)
        k += 1
    thread.join()
    assert graph.spin_until(lambda: len(poses) == len(disp) and all(f.done() for f in futures),
                            timeout=20.0)
    assert all(f.result().results[0].successful for f in futures) and len(futures) > 20
    # every pose still solves its input
    for msg in poses[::25]:
        row = disp[msg.header.stamp.sec - 1]  # stamped from 1: 0 is unstamped
        np.testing.assert_allclose(inverse_kinematics(GEOMETRY, np.asarray(pose_vector(msg))),
                                   row, atol=1e-7)
    assert node.pipeline.stats.total_failures == 0


def test_restart_with_the_same_params_file(ros_domain_id, tmp_path):
    params = tmp_path / 'p.yaml'
    params.write_text("stewart_fk_node:\n  ros__parameters:\n    frame_id: 'rig'\n"
                      '    solver.threshold: 5.0e-4\n')
    exe = os.path.join(sys.prefix, 'lib', 'stewart_fk_node', 'stewart_fk_node')
    for _ in range(2):
        graph = Harness(ros_domain_id)
        proc = subprocess.Popen([exe, '--ros-args', '--params-file', str(params)],
                                stderr=subprocess.PIPE, text=True)
        try:
            poses = graph.poses()
            pub = graph.publisher()
            graph.wait_for_subscriber(pub, timeout=20.0)
            pose = np.array([0.02, 0.01, -0.03, 0.02, 0.01, 0.2])
            msg = joint_state(NAMES, inverse_kinematics(GEOMETRY, pose))
            assert graph.publish_until(pub, msg, lambda: poses, timeout=15.0)
            assert poses[0].header.frame_id == 'rig'
            np.testing.assert_allclose(pose_vector(poses[0]), pose, atol=1e-7)
            proc.terminate()
            _, err = proc.communicate(timeout=20)
            assert proc.returncode == 0 and 'Traceback' not in err
        finally:
            if proc.poll() is None:
                proc.kill()
            graph.close()
