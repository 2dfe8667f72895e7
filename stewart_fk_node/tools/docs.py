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
Write the README's generated tables and config/stewart_fk.yaml from the code (``make docs``).

Each table stands between ``<!-- generated: NAME -->`` and ``<!-- end: NAME -->``;
``--check`` changes nothing and exits 1 when a file differs from what the code says.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from typing import Callable, Dict, Optional, Sequence

from ..params import table, topics
from ..pipeline import diagnostics

SECTIONS: Dict[str, Callable[[], str]] = {
    'topics': topics.render_markdown,
    'parameters': table.render_markdown,
    'solver_stats': diagnostics.render_stats_table,
    'diagnostics': diagnostics.render_diagnostics_table,
}


def regenerate(text: str) -> str:
    """
    Return ``text`` with each generated section replaced by what the code renders now.

    :raises ValueError: naming a section that ``text`` lacks or holds twice.
    """
    for name, render in SECTIONS.items():
        pattern = re.compile(rf'(<!-- generated: {name} -->\n).*?(<!-- end: {name} -->)',
                             re.S)
        found = len(pattern.findall(text))
        if found != 1:
            raise ValueError(f'README: the generated section {name!r} is there {found} times')
        text = pattern.sub(lambda m: m.group(1) + render() + m.group(2), text)
    return text


def _update(path: str, new: str, check: bool) -> bool:
    """Write ``new`` to ``path`` (or only compare, with ``check``); return whether it differed."""
    with open(path, encoding='utf-8') as handle:
        old = handle.read()
    if old != new and not check:
        with open(path, 'w', encoding='utf-8') as handle:
            handle.write(new)
    return old != new


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Regenerate (or ``--check``) README.md and config/stewart_fk.yaml in a checkout."""
    parser = argparse.ArgumentParser(prog='python -m stewart_fk_node.tools.docs',
                                     description=__doc__.strip().splitlines()[0])
    parser.add_argument('--root', default='.', help='the checkout (default: here)')
    parser.add_argument('--check', action='store_true', help='compare only; exit 1 if stale')
    args = parser.parse_args(argv)
    readme = os.path.join(args.root, 'README.md')
    config = os.path.join(args.root, 'config', 'stewart_fk.yaml')
    try:
        with open(readme, encoding='utf-8') as handle:
            text = regenerate(handle.read())
    except (OSError, ValueError) as exc:
        print(f'docs: {exc}', file=sys.stderr)
        return 2
    stale = [path for path, new in ((readme, text), (config, table.render_yaml()))
             if _update(path, new, args.check)]
    for path in stale:
        print(f'docs: {path} {"differs from the code" if args.check else "regenerated"}')
    return 1 if stale and args.check else 0


if __name__ == '__main__':
    sys.exit(main())
