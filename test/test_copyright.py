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
Every source file carries the copyright and Apache-2.0 notice (ament_copyright's rule).

In a git clone ament_copyright also checks the repository's root: LICENSE must be the whole
Apache-2.0 text and CONTRIBUTING.md must carry its contribution clause. ``colcon test`` on a
clone runs that rule; the pip route has no ament_copyright, so the same rule is held here.
"""

import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
NOTICE = re.compile(
    r'\A(#!.*\n)?# Copyright \d{4}(-\d{4})? [^\n]+\n#\n'
    r'# Licensed under the Apache License, Version 2\.0 \(the "License"\);\n')


# What ament_copyright's Apache-2.0 templates require of the two root files (in order).
LICENSE_PARTS = ('Apache License Version 2.0, January 2004',
                 'TERMS AND CONDITIONS FOR USE, REPRODUCTION, AND DISTRIBUTION',
                 '1. Definitions.', '5. Submission of Contributions.',
                 '9. Accepting Warranty or Additional Liability.',
                 'END OF TERMS AND CONDITIONS', 'APPENDIX: How to apply the Apache License')
CONTRIBUTING_PARTS = (
    'Any contribution that you make to this repository will be under the Apache 2 License, '
    'as dictated by that [license](http://www.apache.org/licenses/LICENSE-2.0.html):',
    '5. Submission of Contributions. Unless You explicitly state otherwise, any Contribution '
    'intentionally submitted for inclusion in the Work by You to the Licensor shall be under '
    'the terms and conditions of this License, without any additional terms or conditions.')


def _in_order(text, parts):
    """Return the parts not found in ``text`` in this order (white space folded, as ament)."""
    flat = ' '.join(text.split())
    missing, at = [], -1
    for part in parts:
        found = flat.find(part, at + 1)
        if found == -1:
            missing.append(part)
        else:
            at = found
    return missing


@pytest.mark.copyright
@pytest.mark.linter
def test_the_root_files_are_those_a_git_clone_is_checked_for():
    assert _in_order((ROOT / 'LICENSE').read_text(encoding='utf-8'), LICENSE_PARTS) == []
    assert _in_order((ROOT / 'CONTRIBUTING.md').read_text(encoding='utf-8'),
                     CONTRIBUTING_PARTS) == []


def test_the_root_file_rule_bites():
    assert _in_order('Apache License Version 2.0, January 2004 (a notice only)',
                     LICENSE_PARTS) == list(LICENSE_PARTS[1:])


def _sources():
    for folder in ('stewart_fk_node', 'test', 'launch'):
        yield from sorted((ROOT / folder).rglob('*.py'))
    yield ROOT / 'setup.py'


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    try:
        from ament_copyright.main import main  # the system ROS 2 route has it
    except ImportError:  # not on PyPI: the same rule, for the Apache-2.0 notice used here
        missing = [str(p.relative_to(ROOT)) for p in _sources()
                   if not NOTICE.match(p.read_text(encoding='utf-8'))]
        assert missing == [], f'no copyright / Apache-2.0 notice: {missing}'
    else:
        assert main(argv=['.', 'test']) == 0, 'Found errors'
