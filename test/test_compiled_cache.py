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

"""Cached kernels compiled from other sources are dropped before anything compiles."""

import os
import subprocess
import sys

from stewart_fk_node.compiled_cache import (COMPILED_ROOMS, drop_stale_kernels,
                                            sources_digest, STAMP)


def _package(tmp_path):
    for room in COMPILED_ROOMS:
        (tmp_path / room / '__pycache__').mkdir(parents=True)
        (tmp_path / room / 'mod.py').write_text(f'# {room}\n')
    return tmp_path


def _kernels(package):
    paths = [package / room / '__pycache__' / f'mod.f-1.py311.{ext}'
             for room in COMPILED_ROOMS for ext in ('nbi', '1.nbc')]
    for path in paths:
        path.write_bytes(b'machine code')
    return paths


def test_kernels_of_other_sources_are_dropped_and_those_of_these_kept(tmp_path):
    package = _package(tmp_path)
    old = _kernels(package)
    assert drop_stale_kernels(str(package))  # no stamp yet: compiled from who knows what
    assert not any(path.exists() for path in old)
    stamp = package / '__pycache__' / STAMP
    assert stamp.read_text().strip() == sources_digest(str(package))
    fresh = _kernels(package)
    other = package / 'cycle' / '__pycache__' / 'keep.cpython-311.pyc'
    other.write_bytes(b'bytecode')
    assert not drop_stale_kernels(str(package))  # the same sources: kept
    assert all(path.exists() for path in fresh)
    (package / 'wire' / 'mod.py').write_text('# wire, changed\n')  # a callee's file only
    assert drop_stale_kernels(str(package))
    assert not any(path.exists() for path in fresh) and other.exists()
    assert not drop_stale_kernels(str(package))


def test_a_read_only_package_is_left_as_it_is(tmp_path):
    package = _package(tmp_path)
    kernels = _kernels(package)
    for room in COMPILED_ROOMS:
        os.chmod(package / room / '__pycache__', 0o555)
    os.chmod(package, 0o555)
    try:
        if os.access(package, os.W_OK):  # root writes anyway: nothing to show here
            return
        assert not drop_stale_kernels(str(package))
        assert all(path.exists() for path in kernels)
    finally:
        os.chmod(package, 0o755)
        for room in COMPILED_ROOMS:
            os.chmod(package / room / '__pycache__', 0o755)


def test_importing_the_package_stamps_its_sources():
    code = ('import os, stewart_fk_node as p\n'
            'from stewart_fk_node.compiled_cache import STAMP, sources_digest\n'
            'here = os.path.dirname(p.__file__)\n'
            'print(open(os.path.join(here, "__pycache__", STAMP)).read().strip() '
            '== sources_digest(here))\n')
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == 'True'
