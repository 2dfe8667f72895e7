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

"""The numerical core must not need ROS."""

import pathlib
import re
import subprocess
import sys

CORE = pathlib.Path(__file__).resolve().parents[1] / 'stewart_fk_node' / 'core'


def test_core_sources_do_not_import_rclpy():
    pattern = re.compile(r'^\s*(import|from)\s+(rclpy|rosbags|onnxruntime)\b', re.M)
    offenders = [p.name for p in CORE.iterdir() if p.suffix in ('.py', '.pyx', '.pxd')
                 and pattern.search(p.read_text())]
    assert offenders == []


def test_importing_core_loads_no_ros_module():
    code = ('import sys, stewart_fk_node.core as c; c.solve_once(c.paper_preset(), [0.1] * 6); '
            'bad = [m for m in sys.modules if m.split(".")[0] in '
            '("rclpy", "rosidl_parser", "sensor_msgs", "onnxruntime")]; '
            'print(bad); sys.exit(1 if bad else 0)')
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stdout + done.stderr


PACKAGE = CORE.parent


def _modules():
    """Return {dotted module name: path} of the package's sources (Python and Cython)."""
    out = {}
    for path in [*PACKAGE.rglob('*.py'), *PACKAGE.rglob('*.pyx')]:
        parts = list(path.relative_to(PACKAGE.parent).with_suffix('').parts)
        if parts[-1] == '__init__':
            parts = parts[:-1]
        out['.'.join(parts)] = path
    return out


def _imports(name, path):
    """Return the package modules ``name`` imports (anywhere in it, lazily too)."""
    import ast
    package = name if path.name == '__init__.py' else name.rsplit('.', 1)[0]
    found = set()
    if path.suffix == '.pyx':  # Cython: its (c)imports of the package's modules, by line
        for dots, module in re.findall(r'^from (\.+)(\S*) c?import', path.read_text(), re.M):
            base = package.split('.')[:len(package.split('.')) - len(dots) + 1]
            found.add('.'.join(base + ([module] if module else [])))
        return found
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = package.split('.')[:len(package.split('.')) - node.level + 1]
            target = '.'.join(base + ([node.module] if node.module else []))
            found.add(target)
            found.update(f'{target}.{alias.name}' for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and (node.module or '').startswith(
                'stewart_fk_node'):
            found.add(node.module)
    return found


def test_rclpy_is_imported_only_in_ros_and_tools():
    pattern = re.compile(r'^\s*(import|from)\s+rclpy\b', re.M)
    offenders = [str(p.relative_to(PACKAGE)) for p in PACKAGE.rglob('*.py')
                 if pattern.search(p.read_text())
                 and p.relative_to(PACKAGE).parts[0] not in ('ros', 'tools')]
    assert offenders == []


# The package's rooms from the ground floor up: a module imports from its own room and the
# rooms below it only (README's Layout, docs/design.md).
ROOMS = ('core', 'wire', 'params', 'guess', 'pipeline', 'cycle', 'ros', 'tools', 'testing')


def _room(module):
    parts = module.split('.')
    return parts[1] if len(parts) > 1 else ''


def _upward(graph):
    """Return the edges of ``graph`` that run from a room to one above it."""
    floor = {room: k for k, room in enumerate(ROOMS)}
    return sorted(f'{name} -> {target}' for name, targets in graph.items()
                  for target in targets
                  if floor[_room(target)] > floor[_room(name)])


def _graph():
    modules = _modules()
    return {name: {m for m in _imports(name, path) if m in modules and m != name and _room(m)}
            for name, path in modules.items() if _room(name)}


def test_every_room_has_a_floor():
    assert {_room(name) for name in _graph()} == set(ROOMS)


def test_no_import_runs_up_a_floor():
    assert _upward(_graph()) == []


def test_an_import_up_a_floor_is_caught():
    graph = {'stewart_fk_node.wire.cdr': {'stewart_fk_node.cycle.outputs'},
             'stewart_fk_node.cycle.outputs': {'stewart_fk_node.wire.cdr'}}
    assert _upward(graph) == ['stewart_fk_node.wire.cdr -> stewart_fk_node.cycle.outputs']


def test_no_module_of_the_package_imports_in_a_circle():
    modules = _modules()
    graph = {name: {m for m in _imports(name, path) if m in modules and m != name}
             for name, path in modules.items()}
    for name in graph:  # a package's __init__ is not an edge back to its own modules
        graph[name] = {m for m in graph[name] if not name.startswith(m + '.')}
    state, stack = {}, []

    def visit(node):
        state[node] = 'open'
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 'open':
                raise AssertionError(' -> '.join(stack[stack.index(nxt):] + [nxt]))
            if nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = 'done'

    for name in sorted(graph):
        if name not in state:
            visit(name)
