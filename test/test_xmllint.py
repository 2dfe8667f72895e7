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

"""The package's XML files: well formed, and package.xml a format-3 ament_python manifest."""

import pathlib
import shutil
import xml.etree.ElementTree as ElementTree

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
XML_FILES = sorted(p for p in ROOT.rglob('*.xml') if not any(
    part.startswith('.venv') or part in ('build', 'install', 'log')
    for part in p.relative_to(ROOT).parts))


@pytest.mark.xmllint
@pytest.mark.linter
@pytest.mark.parametrize('path', XML_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_xml_is_well_formed(path):
    ElementTree.parse(path)  # raises ParseError with the line and column


@pytest.mark.xmllint
@pytest.mark.linter
def test_package_xml_is_a_format_3_ament_python_manifest():
    root = ElementTree.parse(ROOT / 'package.xml').getroot()
    assert root.tag == 'package' and root.get('format') == '3'
    for tag in ('name', 'version', 'description', 'maintainer', 'license'):
        assert (root.findtext(tag) or '').strip(), tag
    assert root.findtext('name') == 'stewart_fk_node'
    assert root.find('maintainer').get('email')
    assert root.findtext('export/build_type') == 'ament_python'
    keys = [e.text for e in root if e.tag.endswith('depend')]
    assert len(keys) == len(set(keys)), 'a dependency is listed twice'


# Keys rosdep cannot install on Ubuntu 24.04 + Jazzy: noble has no python3-numba package, and
# the -pip keys run a system pip that noble refuses (PEP 668). The tools' pip-only packages go
# into the workspace venv from requirements/runtime.txt (README: ROS route).
NOT_ON_NOBLE = ('python3-numba',)
VENV_PACKAGES = ('onnxruntime', 'rosbags')
# What builds the C extensions: rosdistro's keys (base.yaml cython3, python.yaml python3-dev).
BUILD_KEYS = ('cython3', 'python3-dev')


def test_every_rosdep_key_installs_on_noble_and_the_rest_is_in_the_venv_step():
    root = ElementTree.parse(ROOT / 'package.xml').getroot()
    keys = [e.text for e in root if e.tag.endswith('depend')]
    assert [k for k in keys if k in NOT_ON_NOBLE or k.endswith('-pip')] == []
    runtime = (ROOT / 'requirements' / 'runtime.txt').read_text()
    pinned = {line.split('==')[0].lower() for line in runtime.splitlines()
              if line and not line.startswith('#')}
    assert set(VENV_PACKAGES) <= pinned
    assert not pinned & {'numba', 'llvmlite'}
    assert [e.text for e in root if e.tag == 'build_depend'] == list(BUILD_KEYS)
    readme = (ROOT / 'README.md').read_text()
    assert 'python3 -m venv --system-site-packages' in readme
    assert 'requirements/install_missing.py' in readme and 'requirements/runtime.txt' in readme


@pytest.mark.xmllint
@pytest.mark.linter
@pytest.mark.skipif(shutil.which('xmllint') is None, reason='xmllint (libxml2-utils) absent')
def test_ament_xmllint():
    # Where xmllint exists (a ROS 2 machine), ament's own linter too; it reads the schemas
    # that package.xml names, so it wants the network.
    from ament_xmllint.main import main
    assert main(argv=[str(p) for p in XML_FILES]) == 0, 'Found errors'
