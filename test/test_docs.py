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

"""The manual stays a manual, and what it says of the code is generated from the code."""

import pathlib
import re
import subprocess

from package_info import executables
import pytest
from stewart_fk_node.params.file import load_params_file
from stewart_fk_node.params.table import PARAMS, render_yaml
from stewart_fk_node.tools.docs import regenerate, SECTIONS

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = (ROOT / 'README.md').read_text()
PAPER = 'An Efficient Numerical Method for Forward Kinematics of Parallel Robots'


def test_the_readme_tables_are_what_the_code_renders():
    assert regenerate(README) == README, 'run `make docs`'
    for name, render in SECTIONS.items():
        assert f'<!-- generated: {name} -->\n{render()}<!-- end: {name} -->' in README


def test_config_file_is_the_table_and_loads():
    config = ROOT / 'config' / 'stewart_fk.yaml'
    assert config.read_text() == render_yaml(), 'run `make docs`'
    values = load_params_file(str(config))
    documented = {spec.name for spec in PARAMS if spec.default != []}
    assert set(values) == documented


def test_the_readme_is_a_manual():
    assert len(README.splitlines()) < 400
    assert PAPER in README
    for section in ('## Install', '## The two commands', '## Quick start',
                    '## Your own platform', '## Tuning at run time', '## Replaying a bag',
                    '## Launch and lifecycle', '## Troubleshooting', '## ROS interface',
                    '## Parameters', '## Performance at a glance'):
        assert section in README, section
    # Dated runs and clock times belong in commit messages and docs/benchmarks.md.
    assert not re.search(r'20\d\d-\d\d-\d\d|\b\d\d:\d\d\b', README)


def test_the_readme_names_every_executable_topic_and_command():
    for name in (*executables(), '`joint_states`', '`platform_pose`', '`/diagnostics`',
                 '`~/solver_stats`', 'make test', 'make demo', 'ros2 launch', 'colcon build',
                 'rosdep install', '--check-params'):
        assert name in README, name


@pytest.mark.parametrize('path', ['docs/design.md', 'docs/benchmarks.md', 'docs/realtime.md'])
def test_the_docs_exist(path):
    assert (ROOT / path).read_text().startswith('# ')


def test_no_file_refers_to_a_path_outside_the_repository():
    files = subprocess.run(['git', 'ls-files'], cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split()
    # ../ to a document or the shared folder, in code comments and docstrings too.
    outside = re.compile(r'\.\./(shared|[A-Za-z_]+\.md)')
    found = [f for f in files if f != 'test/test_docs.py' and (ROOT / f).is_file() and f.endswith(
        ('.py', '.md', '.yaml', '.xml', '.txt', '.cfg', 'Makefile'))
        and outside.search((ROOT / f).read_text(errors='replace'))]
    assert found == []


def test_the_viewer_configs_show_what_the_node_publishes():
    import json

    import yaml
    from stewart_fk_node.params.topics import MARKERS, PLATFORM_POSE
    topics = {'/stewart_fk_node/' + MARKERS.name[2:], '/' + PLATFORM_POSE.name}
    rviz = yaml.safe_load((ROOT / 'config' / 'stewart_fk.rviz').read_text())
    manager = rviz['Visualization Manager']
    assert manager['Global Options']['Fixed Frame'] == 'stewart_base'
    shown = {d['Topic']['Value'] for d in manager['Displays'] if 'Topic' in d}
    assert shown == topics
    assert 'rviz_default_plugins/TF' in {d['Class'] for d in manager['Displays']}
    layout = json.loads((ROOT / 'config' / 'stewart_fk.foxglove.json').read_text())
    scene = layout['configById']['3D!platform']
    assert set(scene['topics']) == topics and scene['followTf'] == 'stewart_base'


def _wall_clock_tests(source):
    """Return the tests in ``source`` that bound an elapsed time, and whether each is marked."""
    import ast
    clock = re.compile(r'time\.(monotonic|perf_counter)\(\) - \w+ <|elapsed \* ')
    tree = ast.parse(source)
    scripts = {t.id: ast.get_source_segment(source, n) for n in tree.body
               if isinstance(n, ast.Assign) for t in n.targets if isinstance(t, ast.Name)}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and node.name.startswith('test_'):
            text = ast.get_source_segment(source, node)
            used = [scripts[name] for name in scripts if re.search(rf'\b{name}\b', text)]
            if any(clock.search(part) for part in [text] + used):
                yield node.name, 'pytest.mark.timing' in {
                    ast.unparse(d) for d in node.decorator_list}


def test_every_wall_clock_assert_is_marked_timing():
    # A test that holds an elapsed time to a bound fails on a loaded machine for no fault of
    # the code: it carries the timing marker, so that -m 'not timing' can leave it out there.
    found = {f'{path.name}::{name}': marked
             for path in sorted(pathlib.Path(__file__).parent.rglob('test_*.py'))
             for name, marked in _wall_clock_tests(path.read_text(encoding='utf-8'))}
    assert len(found) >= 5
    assert [name for name, marked in found.items() if not marked] == []
    bare = ('def test_x():\n    start = time.monotonic()\n    assert time.monotonic() '
            '- start < 1\n')  # split, not to be one itself
    assert list(_wall_clock_tests(bare)) == [('test_x', False)]
