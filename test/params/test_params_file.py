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

"""Parameters files read as rcl reads them: sections by node name, scalars, rclpy's names."""

import math

import pytest
import rclpy
from rclpy.node import Node
from stewart_fk_node.params.file import (load_params_file, rcl_scalar, read_params_file,
                                         section_applies)

NAMES = ('/stewart_fk_node', '/robot1/stewart_fk_node', '/a/b/stewart_fk_node')
KEYS = ('/**', '**', 'stewart_fk_node', '/stewart_fk_node', '/robot1/stewart_fk_node',
        'robot1/stewart_fk_node', '/**/stewart_fk_node', '/*/stewart_fk_node', '/robot1/*',
        '/robot1/**', '/**/*', '/*', '/robot2/stewart_fk_node', 'other_node')
SCALARS = ('5e-5', '1.0e-5', '1', '-3', '0x1F', '010', '08', '1.', '.5', 'true', 'True',
           'yes', 'on', 'Off', 'n', 'nan', 'inf', '-inf', '1e', 'abc', "'1.0'", '"true"')


def _file(tmp_path, text, name='params.yaml'):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def _rclpy_overrides(path, namespace):
    """Return the overrides rclpy itself gives a node ``stewart_fk_node`` in ``namespace``."""
    context = rclpy.Context()
    rclpy.init(context=context, args=['x', '--ros-args', '--params-file', path])
    try:
        # Declared from the overrides: what the node was given, through the public API.
        node = Node('stewart_fk_node', namespace=namespace, context=context,
                    automatically_declare_parameters_from_overrides=True)
        overrides = {name: p.value for name, p in node.get_parameters_by_prefix('').items()
                     if name != 'use_sim_time'}  # every node declares it
        node.destroy_node()
        return overrides
    finally:
        rclpy.shutdown(context=context)


def test_sections_apply_to_the_names_rclpy_applies_them_to(tmp_path):
    # rclpy is the oracle: the same file, the same node name, the same answer.
    for key in KEYS:
        path = _file(tmp_path, f"'{key}':\n  ros__parameters:\n    frame_id: 'x'\n")
        for name in NAMES:
            namespace = name.rsplit('/', 1)[0] or '/'
            expected = 'frame_id' in _rclpy_overrides(path, namespace)
            assert section_applies(key, name) == expected, (key, name)


def test_scalars_are_typed_as_rcl_types_them(tmp_path):
    path = _file(tmp_path, '/**:\n  ros__parameters:\n' + ''.join(
        f'    p{k}: {text}\n' for k, text in enumerate(SCALARS)))
    expected = _rclpy_overrides(path, '/')
    for k, text in enumerate(SCALARS):
        quoted = text[0] in '\'"'
        got = rcl_scalar(text.strip('\'"') if quoted else text, quoted)
        want = expected[f'p{k}']
        assert type(got) is type(want), (text, got, want)
        if isinstance(want, float) and math.isnan(want):
            assert math.isnan(got)
        else:
            assert got == want, text


def test_sections_merge_in_file_order_for_the_node_name(tmp_path):
    path = _file(tmp_path, "/**:\n  ros__parameters:\n    frame_id: 'a'\n"
                           '    solver:\n      threshold: 5e-5\n'
                           "/robot1/stewart_fk_node:\n  ros__parameters:\n    frame_id: 'b'\n"
                           "stewart_fk_node:\n  ros__parameters:\n    frame_id: 'c'\n")
    assert load_params_file(path) == {'frame_id': 'c', 'solver.threshold': 5e-5}
    assert load_params_file(path, '/robot1/stewart_fk_node') == {
        'frame_id': 'b', 'solver.threshold': 5e-5}
    given = read_params_file(path, 'robot1/stewart_fk_node')
    assert given.node_name == '/robot1/stewart_fk_node'
    assert given.applied == ('/**', '/robot1/stewart_fk_node')


def test_rclpy_names_pass_through_and_unknown_names_are_listed(tmp_path):
    path = _file(tmp_path, '/**:\n  ros__parameters:\n    use_sim_time: true\n'
                           '    start_type_description_service: false\n'
                           '    qos_overrides:\n      /joint_states:\n        subscription:\n'
                           '          depth: 2000\n'
                           '    rate: 200.0\n    solver.tolerance: 1.0e-9\n')
    given = read_params_file(path)
    assert given.values == {'solver.tolerance': 1e-9}
    assert given.passthrough == {'use_sim_time': True, 'start_type_description_service': False,
                                 'qos_overrides./joint_states.subscription.depth': 2000}
    assert given.unknown == ('rate',)


def test_an_empty_list_leaves_the_parameter_at_its_default(tmp_path):
    path = _file(tmp_path, '/**:\n  ros__parameters:\n    cpu_affinity: []\n'
                           '    geometry.base_points: []\n')
    assert load_params_file(path) == {}


def test_a_file_for_another_node_name_is_said_plainly(tmp_path):
    path = _file(tmp_path, "stewart_fk_node:\n  ros__parameters:\n    frame_id: 'a'\n")
    given = read_params_file(path, '/robot1/stewart_fk_node')
    assert given.values == {} and given.applied == ()
    warning = given.stray_warning()
    assert 'no section applies to /robot1/stewart_fk_node (it has stewart_fk_node)' in warning
    with pytest.raises(ValueError, match='no section applies to /robot1/stewart_fk_node'):
        load_params_file(path, '/robot1/stewart_fk_node')
    assert read_params_file(path).stray_warning() is None


@pytest.mark.parametrize('text, problem', [
    ("/**:\n  ros__parameters:\n    solver.tolerance: 'tight'\n",
     'solver.tolerance: must be double'),
    ('/**:\n  ros__parameters:\n    solver.threshold: 1\n',
     'solver.threshold: must be double, got 1 (int; write 1.0, not 1, for a double)'),
    ('/**:\n  ros__parameters:\n    workspace.min: [1.0, 2]\n',
     'workspace.min: values of one type'),
    ('/**:\n  ros__parameters:\n    solver.max_iterations: 0\n',
     'solver.max_iterations: must be in [1, 1000]'),
    ('stewart_fk_node:\n  other: 1\n', 'stewart_fk_node has no ros__parameters'),
    ('[1, 2]\n', 'expected a mapping of node names'),
    ('a: [\n', 'not valid YAML'),
])
def test_a_bad_params_file_is_a_value_error_naming_the_file(tmp_path, text, problem):
    path = _file(tmp_path, text)
    with pytest.raises(ValueError) as caught:
        load_params_file(path)
    assert str(caught.value).startswith(f'params file {path!r}: ')
    assert problem in str(caught.value)


def test_a_missing_params_file_is_a_value_error(tmp_path):
    with pytest.raises(ValueError, match='No such file'):
        load_params_file(str(tmp_path / 'none.yaml'))


@pytest.mark.parametrize('name', ['', '/robot1/'])
def test_a_bad_node_name_is_refused(tmp_path, name):
    path = _file(tmp_path, "/**:\n  ros__parameters:\n    frame_id: 'a'\n")
    with pytest.raises(ValueError, match='node_name'):
        read_params_file(path, name)


DUPLICATED = """/**:
  ros__parameters:
    geometry.home_length: 0.72
    frame_id: 'rig'
    geometry:
      home_length: 0.719
    frame_id: 'other'
/robot2/stewart_fk_node:
  ros__parameters:
    solver.tolerance: 1.0e-9
    solver:
      tolerance: 1.0e-10
"""


def test_a_name_given_twice_in_a_section_is_listed_with_both_lines(tmp_path):
    given = read_params_file(_file(tmp_path, DUPLICATED))
    assert given.values['frame_id'] == 'other'  # as rcl: the last stands
    assert given.values['geometry.home_length'] == 0.719
    assert [tuple(d) for d in given.duplicates] == [
        ('/**', 'geometry.home_length', 3, 6), ('/**', 'frame_id', 4, 7),
        ('/robot2/stewart_fk_node', 'solver.tolerance', 10, 12)]  # a section of any node
    warnings = given.duplicate_warnings()
    assert len(warnings) == 3
    assert 'geometry.home_length is given twice in section /** (lines 3 and 6): the value ' \
        'of line 6 is used' in warnings[0]


def test_every_loader_warns_of_each_duplicate(tmp_path, capsys):
    from stewart_fk_node.ros.node_main import main
    path = _file(tmp_path, DUPLICATED)
    said = []
    load_params_file(path, warn=said.append)
    assert sum('is given twice' in line for line in said) == 3
    assert main(['stewart_fk_node', '--check-params', path]) == 0
    out = capsys.readouterr().out
    assert sum(line.startswith('warning: ') and 'is given twice' in line
               for line in out.splitlines()) == 3


def test_a_node_with_a_duplicate_in_its_file_warns_naming_both_lines(tmp_path, ros_domain_id):
    from stewart_fk_node.ros.parameters import report_params_file
    path = _file(tmp_path, DUPLICATED)
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = Node('stewart_fk_node', context=context)
        logged = []
        node.get_logger().warning = logged.append  # what the node's log is told
        report_params_file(node, path)
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
    assert sum('is given twice' in line and 'lines' in line for line in logged) == 3
