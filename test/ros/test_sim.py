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

"""stewart_fk_sim and stewart_fk_demo with real rclpy: what they publish and print."""

import os
import re
import signal
import subprocess
import sys
import threading

from geometry_msgs.msg import PoseStamped
import numpy as np
import package_info
import pytest
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from ros_harness import pose_vector
from sensor_msgs.msg import JointState
from stewart_fk_node.core import inverse_kinematics
from stewart_fk_node.core.trajectories import TRAJECTORIES
from stewart_fk_node.ros.sim import SimNode

ROOT = str(package_info.ROOT)

# Seconds each, several processes: `make test-fast` leaves these out.
pytestmark = pytest.mark.slow


def _sim(graph, **params):
    overrides = [Parameter(k, value=v) for k, v in params.items()]
    return graph.add(SimNode(context=graph.context, parameter_overrides=overrides))


def _paired(graph, sim, count=40):
    """Collect joint_states and platform_pose_true; return (JointState, PoseStamped) pairs."""
    joints = graph.collect(JointState, 'joint_states', qos_profile_sensor_data)  # any driver
    truths = graph.collect(PoseStamped, 'platform_pose_true')
    assert graph.spin_until(lambda: len(joints) >= count and len(truths) >= count), \
        (len(joints), len(truths))
    by_stamp = {(t.header.stamp.sec, t.header.stamp.nanosec): t for t in truths}
    pairs = [(j, by_stamp[(j.header.stamp.sec, j.header.stamp.nanosec)]) for j in joints
             if (j.header.stamp.sec, j.header.stamp.nanosec) in by_stamp]
    assert len(pairs) >= count // 2
    return joints, pairs


@pytest.mark.parametrize('trajectory', sorted(TRAJECTORIES))
def test_sim_publishes_the_legs_of_its_true_pose(graph, trajectory):
    sim = _sim(graph, trajectory=trajectory, rate=400.0)
    joints, pairs = _paired(graph, sim, count=300)  # 0.75 s: past a step (every 0.5 s)
    geometry = sim.geometry
    for joint, truth in pairs:
        assert list(joint.name) == sim.joint_names
        assert truth.header.frame_id == 'stewart_base'
        legs = inverse_kinematics(geometry, np.array(pose_vector(truth)))
        np.testing.assert_allclose(joint.position, legs, atol=1e-9)  # displacements, m
    stamps = [j.header.stamp.sec * 10**9 + j.header.stamp.nanosec for j in joints]
    assert all(b > a for a, b in zip(stamps, stamps[1:]))  # one message per tick, in order
    moving = np.ptp([j.position for j in joints], axis=0)
    assert moving.max() > 1e-6  # the legs move: not one pose over and over


def test_sim_takes_the_platform_from_the_nodes_params_file(graph):
    example = os.path.join(ROOT, 'config', 'own_platform_example.yaml')
    sim = _sim(graph, node_params_file=example, rate=200.0, trajectory='all_axes')
    assert sim.joint_names == [f'actuator_{i + 1}' for i in range(6)]
    assert sim.geometry.fingerprint() == 'b95bb0414524291d'
    for joint, truth in _paired(graph, sim, count=20)[1]:  # absolute lengths of its legs
        pose = np.array(pose_vector(truth))
        assert sim.geometry.in_workspace(pose)
        np.testing.assert_allclose(joint.position, sim.geometry.home_lengths
                                   + inverse_kinematics(sim.geometry, pose), atol=1e-9)


def test_sim_lengths_noise_and_duration(graph):
    sim = _sim(graph, **{'input.length_mode': 'length', 'noise_stddev': 1e-4, 'seed': 3,
                         'rate': 200.0, 'duration': 1.0, 'reliability': 'best_effort'})
    joints, pairs = _paired(graph, sim)
    geometry = sim.geometry
    errors = np.array([np.asarray(j.position) - geometry.home_lengths
                       - inverse_kinematics(geometry, np.array(pose_vector(t)))
                       for j, t in pairs])
    # lengths = home lengths + displacements, plus N(0, 1e-4 m) noise per leg
    assert 0.5e-4 < errors.std() < 2e-4 and abs(errors.mean()) < 0.5e-4
    assert graph.spin_until(lambda: sim.finished, timeout=5.0)
    assert sim.done.result() == sim.sent == 200


@pytest.mark.parametrize('name, value, message', [
    ('trajectory', 'circle', 'trajectory'),
    ('rate', 0.0, 'rate'),
    ('reliability', 'sometimes', 'reliability'),
])
def test_sim_refuses_a_bad_parameter_naming_it(graph, name, value, message):
    with pytest.raises(ValueError, match=message):
        _sim(graph, **{name: value})


# The example platform with a yaw range too narrow for the paper's joint-space motion.
NARROW_YAW = {'workspace.min': [-0.2, -0.2, -0.05, -0.08, -0.08, -0.05],
              'workspace.max': [0.2, 0.2, 0.05, 0.08, 0.08, 0.12]}


def test_a_motion_that_leaves_the_workspace_is_refused_naming_where(graph, tmp_path):
    example = os.path.join(ROOT, 'config', 'own_platform_example.yaml')
    with pytest.raises(ValueError, match=r"trajectory: 'actuators_1_3' leaves the workspace "
                                         r'of this platform \(yaw -?0\.\d+ rad [<>] '
                                         r'workspace\.m(in|ax) -?0\.05 rad at t = '):
        _sim(graph, node_params_file=example, trajectory='actuators_1_3', **NARROW_YAW)
    for name in ('eq23', 'all_axes', 'steps'):  # defined in pose space: mapped into it
        assert _sim(graph, node_params_file=example, trajectory=name, **NARROW_YAW)
    params = tmp_path / 'narrow.yaml'
    params.write_text(open(example).read().replace(
        'workspace.min: [-0.2, -0.2, -0.3,', 'workspace.min: [-0.2, -0.2, -0.05,').replace(
        'workspace.max: [0.2, 0.2, 0.3,', 'workspace.max: [0.2, 0.2, 0.05,'))
    done = subprocess.run([os.path.join(sys.prefix, 'lib', 'stewart_fk_node', 'stewart_fk_sim'),
                           '--ros-args', '--params-file', str(params), '-p',
                           f'node_params_file:={params}', '-p', 'trajectory:=actuators_1_3'],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert done.stderr.startswith('stewart_fk_sim: configuration error: trajectory: '
                                  "'actuators_1_3' leaves the workspace"), done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


def test_demo_runs_the_main_job_and_summarizes(ros_domain_id):
    done = subprocess.run([sys.executable, '-m', 'stewart_fk_node.tools.demo_main', '--duration',
                           '2', '--rate', '250'], capture_output=True, text=True, timeout=120,
                          env=dict(os.environ))
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    summary = re.search(r'^summary: 500 inputs in [0-9.]+ s, 500 poses, 0 failures$',
                        done.stdout, re.MULTILINE)
    assert summary, done.stdout[-2000:]
    error = re.search(r'max error against the true pose: (\S+) mm, (\S+) deg', done.stdout)
    assert float(error[1]) < 1e-3 and float(error[2]) < 1e-4, error[0]  # 1 um, 0.1 mdeg
    assert 'Traceback' not in done.stderr


def test_demo_runs_ones_own_platform_from_its_params_file(ros_domain_id, tmp_path):
    example = os.path.join(ROOT, 'config', 'own_platform_example.yaml')
    done = subprocess.run([sys.executable, '-m', 'stewart_fk_node.tools.demo_main', '--duration',
                           '1', '--rate', '200', '--params-file', example, '--plot',
                           str(tmp_path / 'demo.png')], capture_output=True,
                          text=True, timeout=120, env=dict(os.environ))
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    assert re.search(r'^summary: 200 inputs in [0-9.]+ s, 200 poses, 0 failures$', done.stdout,
                     re.MULTILINE), done.stdout[-2000:]
    assert (tmp_path / 'demo.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'  # --plot


@pytest.mark.parametrize('rate', ['500', '2000'])
def test_demo_ctrl_c_summarizes_and_stops_its_node(ros_domain_id, rate):
    # Ctrl-C used to raise KeyboardInterrupt inside rclpy's take_message now and then: a
    # RuntimeError traceback, exit 1 (CI once at 500 Hz; 2 of 20 at 2 kHz). 2 kHz makes
    # that more likely: each run is a fair chance to see it come back.
    demo = subprocess.Popen([sys.executable, '-u', '-m', 'stewart_fk_node.tools.demo_main',
                             '--duration', '60', '--rate', rate], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=dict(os.environ))
    watchdog = threading.Timer(90.0, demo.kill)  # readline() has no timeout of its own
    watchdog.start()
    try:
        assert 'Ctrl-C stops' in demo.stdout.readline()  # the motion starts now
        with open(f'/proc/{demo.pid}/task/{demo.pid}/children') as handle:
            node_pids = [int(pid) for pid in handle.read().split()]
        assert len(node_pids) == 1  # the node's own process
        assert 'error' in demo.stdout.readline()  # a status line: the node answers
        demo.send_signal(signal.SIGINT)
        out, err = demo.communicate(timeout=30)
    finally:
        watchdog.cancel()
        if demo.poll() is None:
            demo.kill()
            demo.communicate()
    assert demo.returncode == 0, err[-2000:]
    assert re.search(r'^summary: \d+ inputs in [0-9.]+ s, \d+ poses', out, re.MULTILINE), out
    assert 'Traceback' not in err
    assert not os.path.exists(f'/proc/{node_pids[0]}')  # stopped and reaped, no orphan


def test_sim_is_a_platform_off_its_file_measured_by_a_tracker(graph):
    from stewart_fk_node.core import paper_preset
    sim = _sim(graph, rate=200.0, trajectory='all_axes', true_geometry_error_m=5e-4,
               true_geometry_seed=4, **{'tracker.rate': 50.0})
    assert sim.true_geometry.fingerprint() != paper_preset().fingerprint()
    measured = graph.collect(PoseStamped, 'tracker_pose')
    joints, pairs = _paired(graph, sim, count=60)
    assert graph.spin_until(lambda: len(measured) >= 20)
    for joint, truth in pairs:  # the legs are the built platform's, not the file's
        np.testing.assert_allclose(joint.position, inverse_kinematics(
            sim.true_geometry, np.array(pose_vector(truth))), atol=1e-9)
    truths = {(t.header.stamp.sec, t.header.stamp.nanosec): pose_vector(t) for _, t in pairs}
    errors = np.array([np.subtract(pose_vector(m), truths[key]) for m in measured
                       if (key := (m.header.stamp.sec, m.header.stamp.nanosec)) in truths])
    assert len(errors) >= 5
    assert np.all(np.abs(errors[:, 3:]) < 5 * 2e-5) and np.all(np.abs(errors[:, :3]) < 5 * 3.5e-5)
    assert errors[:, 3:].std() > 2e-6  # noisy, as the tracker's noise says
