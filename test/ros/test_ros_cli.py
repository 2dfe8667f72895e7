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
What the real ros2 command line does to the node, held with rclpy.

``ros2 param dump`` lists every name, then asks for all of them in one request and writes
them under the node's fully qualified name; ``ros2 param set`` reads its value as YAML
(PyYAML: ``5e-5`` is a string there); ``ros2 launch`` applies files by fully qualified
node name and forwards a second SIGINT.
"""

import ast
import os
import re
import signal
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import package_info
import pytest
from rcl_interfaces.msg import Parameter as ParameterMsg, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters
from rclpy.parameter import Parameter, parameter_value_to_python
from ros_harness import joint_state, pose_vector
from stewart_fk_node.core import inverse_kinematics
from stewart_fk_node.params.table import BY_NAME
from stewart_fk_node.params.topics import TRAJECTORY_NAMES
from stewart_fk_node.ros.node_main import main as node_main
from stewart_fk_node.ros.sim import SimNode
import yaml

ROOT = str(package_info.ROOT)
EXAMPLE = os.path.join(ROOT, 'config', 'own_platform_example.yaml')
BIN = os.path.join(sys.prefix, 'lib', 'stewart_fk_node')


def _call(graph, node_name, srv_type, service, request):
    client = graph.probe.create_client(srv_type, f'{node_name}/{service}')
    assert client.wait_for_service(timeout_sec=10.0)
    future = client.call_async(request)
    assert graph.spin_until(future.done)
    graph.probe.destroy_client(client)
    return future.result()


def _dump(graph, node_name):
    """Return what ``ros2 param dump NODE`` writes: {fqn: {'ros__parameters': nested}}."""
    names = _call(graph, node_name, ListParameters, 'list_parameters',
                  ListParameters.Request()).result.names
    answer = _call(graph, node_name, GetParameters, 'get_parameters',
                   GetParameters.Request(names=names))
    assert len(answer.values) == len(names), 'an all-names request answered with nothing'
    tree = {}
    for name, value in zip(names, answer.values):
        assert value.type != ParameterType.PARAMETER_NOT_SET, name
        *path, leaf = name.split('.')
        branch = tree
        for part in path:
            branch = branch.setdefault(part, {})
        branch[leaf] = parameter_value_to_python(value)
    return {node_name: {'ros__parameters': tree}}


def test_every_parameter_answers_a_request_for_all_of_them(graph, make_node):
    node = make_node('/robot1')
    dumped = _dump(graph, '/robot1/stewart_fk_node')['/robot1/stewart_fk_node']
    params = dumped['ros__parameters']
    assert params['cpu_affinity'] == [] and params['geometry']['base_points'] == []
    assert node.describe_parameter('cpu_affinity').read_only
    refused = node.set_parameters([Parameter('geometry.home_lengths', value=[0.5] * 6)])[0]
    assert not refused.successful and 'read-only' in refused.reason


def test_a_dump_loads_back_under_its_namespace(graph, make_node, tmp_path, capsys):
    make_node('/robot1', EXAMPLE)
    dump = _dump(graph, '/robot1/stewart_fk_node')
    path = tmp_path / 'dump.yaml'
    path.write_text(yaml.dump(dump, default_flow_style=False))  # as ros2 param dump writes
    again = make_node('/robot1', str(path))
    assert again.pipeline.joint_names == [f'actuator_{i + 1}' for i in range(6)]
    first = dump['/robot1/stewart_fk_node']['ros__parameters']
    assert _dump(graph, '/robot1/stewart_fk_node')['/robot1/stewart_fk_node'][
        'ros__parameters'] == first
    # --check-params checks the section that node gets, and says when none applies.
    assert node_main(['stewart_fk_node', '--check-params', str(path), '--node-name',
                      '/robot1/stewart_fk_node']) == 0
    assert "joint_names: ['actuator_1'" in capsys.readouterr().out
    assert node_main(['stewart_fk_node', '--check-params', str(path)]) == 2
    assert 'no section applies to /stewart_fk_node (it has /robot1/stewart_fk_node)' in \
        capsys.readouterr().err


def _launch_defaults():
    """Return the default of every DeclareLaunchArgument of the launch file (read as code)."""
    tree = ast.parse(open(os.path.join(ROOT, 'launch', 'stewart_fk.launch.py')).read())
    defaults = {}
    for call in ast.walk(tree):
        if isinstance(call, ast.Call) and getattr(call.func, 'id', '') == 'DeclareLaunchArgument':
            given = {k.arg: k.value for k in call.keywords}
            if isinstance(given.get('default_value'), ast.Constant):
                defaults[call.args[0].value] = given['default_value'].value
    return defaults


@pytest.mark.slow
@pytest.mark.parametrize('trajectory', ['launch', 'default'] + sorted(TRAJECTORY_NAMES))
def test_a_namespaced_node_and_sim_run_the_platform_of_the_file(graph, make_node, trajectory):
    # What `ros2 launch ... params_file:=own_platform_example.yaml namespace:=robot1
    # with_sim:=true` starts: both under /robot1, the sim with the launch file's trajectory;
    # and what the Quick start's two `ros2 run` commands start with that file: the sim's
    # default, or any trajectory by name.
    chosen = {'launch': [Parameter('trajectory', value=_launch_defaults()['trajectory'])],
              'default': []}.get(trajectory, [Parameter('trajectory', value=trajectory)])
    node = make_node('/robot1', EXAMPLE)
    sim = graph.add(SimNode(context=graph.context, namespace='/robot1', parameter_overrides=[
        Parameter('node_params_file', value=EXAMPLE), Parameter('rate', value=100.0),
        *chosen]))
    assert node.pipeline.joint_names == sim.joint_names == [
        f'actuator_{i + 1}' for i in range(6)]
    assert node.pipeline.geometry.fingerprint() == sim.geometry.fingerprint()
    poses = graph.poses('/robot1/platform_pose')
    assert graph.spin_until(lambda: len(poses) >= 20, timeout=20.0), len(poses)
    for pose in poses:
        assert sim.geometry.in_workspace(np.array(pose_vector(pose)))


def test_namespaced_nodes_are_told_apart_in_the_diagnostics(graph, make_node):
    make_node('/robot1').set_parameters([Parameter('diagnostics.period', value=0.1)])
    make_node('/robot2').set_parameters([Parameter('diagnostics.period', value=0.1)])
    arrays = graph.collect(DiagnosticArray, '/diagnostics')
    names = set()
    assert graph.spin_until(lambda: names.update(
        s.name for a in arrays for s in a.status) or len(names) >= 2, timeout=10.0)
    assert names == {'robot1/stewart_fk_node: forward kinematics',
                     'robot2/stewart_fk_node: forward kinematics'}
    # Aggregators and dashboards key by hardware_id: by default one per namespace.
    assert {(s.name, s.hardware_id) for a in arrays for s in a.status} == {
        ('robot1/stewart_fk_node: forward kinematics', 'robot1/stewart_platform'),
        ('robot2/stewart_fk_node: forward kinematics', 'robot2/stewart_platform')}


def test_the_hardware_id_is_the_parameters_when_given_and_stewart_platform_at_the_root(
        graph, make_node):
    assert make_node().hardware_id == 'stewart_platform'
    node = make_node('/lab/robot3', **{'diagnostics.hardware_id': 'rig_7'})
    assert node.hardware_id == 'rig_7'
    assert make_node('/lab/robot4').hardware_id == 'lab/robot4/stewart_platform'


def _ros2cli_value(text):
    """Return the ParameterValue ``ros2 param set`` makes of ``text`` (ros2param's rule)."""
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        value = text
    if isinstance(value, bool):
        return ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=value)
    if isinstance(value, int):
        return ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=value)
    if isinstance(value, float):
        return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)
    return ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=str(value))


def test_the_readmes_param_set_commands_are_taken(graph, make_node):
    make_node()
    readme = open(os.path.join(ROOT, 'README.md'), encoding='utf-8').read()
    commands = re.findall(r'^(?:\$ )?ros2 param set (\S+) (\S+) (\S+)(.*)$\n(.*)', readme,
                          re.MULTILINE)
    taken = [(node, name, value) for node, name, value, _, after in commands
             if not after.startswith('Setting parameter failed')]
    assert taken, 'the README shows no accepted ros2 param set'
    for node_name, name, text in taken:
        assert name in BY_NAME and not BY_NAME[name].read_only
        result = _call(graph, node_name, SetParameters, 'set_parameters', SetParameters.Request(
            parameters=[ParameterMsg(name=name, value=_ros2cli_value(text))])).results[0]
        assert result.successful, (name, text, result.reason)


def test_a_stray_params_file_is_warned_about(ros_domain_id, tmp_path):
    old = tmp_path / 'old.yaml'
    old.write_text("stewart_fk_node:\n  ros__parameters:\n    frame_id: 'rig'\n")
    proc = subprocess.Popen([os.path.join(BIN, 'stewart_fk_node'), '--ros-args', '-r',
                             '__ns:=/robot1', '--params-file', str(old)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        lines = []
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and not any('listening on' in x for x in lines):
            lines.append(proc.stdout.readline())
    finally:
        proc.send_signal(signal.SIGINT)
        lines += proc.communicate(timeout=30)[0].splitlines()
    warned = [x for x in lines if 'WARN' in x and str(old) in x]
    assert len(warned) == 1, lines
    assert 'no section applies to /robot1/stewart_fk_node (it has stewart_fk_node)' in \
        warned[0] and 'running with the defaults' in warned[0]


@pytest.mark.slow
@pytest.mark.parametrize('name', ['stewart_fk_node', 'stewart_fk_sim'])
def test_a_repeated_sigint_ends_quietly(graph, name):
    # ros2 launch: the terminal's Ctrl-C reaches the group, then launch sends its own.
    proc = subprocess.Popen([os.path.join(BIN, name)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        topic = 'platform_pose' if name == 'stewart_fk_node' else 'joint_states'
        assert graph.spin_until(lambda: graph.probe.count_publishers(topic) > 0, 60.0)
        graph.spin_for(0.5)
        proc.send_signal(signal.SIGINT)
        time.sleep(0.01)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert 'Traceback' not in err and 'KeyboardInterrupt' not in err, err


def test_the_poses_of_a_namespaced_node_come_from_its_file(graph, make_node):
    node = make_node('/robot1', EXAMPLE)
    poses = graph.poses('/robot1/platform_pose')
    pub = graph.publisher(topic='/robot1/joint_states')
    graph.wait_for_subscriber(pub)
    geometry = node.pipeline.geometry
    pose = geometry.workspace_centre + np.array([0.01, -0.02, 0.03, 0.01, 0.0, 0.02])
    lengths = geometry.home_lengths + inverse_kinematics(geometry, pose)
    msg = joint_state(node.pipeline.joint_names, lengths, sec=3)
    assert graph.publish_until(pub, msg, lambda: poses)
    np.testing.assert_allclose(pose_vector(poses[0]), pose, atol=1e-8)
