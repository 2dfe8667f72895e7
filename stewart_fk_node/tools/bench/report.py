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

"""Markdown tables and the machine line every benchmark table is printed with."""

from __future__ import annotations

import os
import platform
import re
import sysconfig
import time
from typing import List, Sequence

import numpy as np


def table(title: str, header: Sequence[str], rows: List[Sequence[object]]) -> str:
    """Return a markdown table under ``title``, columns padded to their widths."""
    cells = [list(map(str, header))] + [[str(c) for c in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    lines = [title, '']
    for k, row in enumerate(cells):
        lines.append('| ' + ' | '.join(c.ljust(w) for c, w in zip(row, widths)) + ' |')
        if k == 0:
            lines.append('|' + '|'.join('-' * (w + 2) for w in widths) + '|')
    return '\n'.join(lines) + '\n'


def machine_line() -> str:
    """Where and how the figures were made (the C compiler of the solver's extensions)."""
    compiler = (sysconfig.get_config_var('CC') or 'cc').split()[0]
    return (f'machine: {platform.machine()} {platform.processor() or ""} '
            f'{os.cpu_count()} cores, Python {platform.python_version()}, '
            f'numpy {np.__version__}, extensions by {compiler}; '
            f'{time.strftime("%Y-%m-%d %H:%M")}')


# The sections of the markdown file (--markdown), in the file's order: one per mode.
SECTIONS = {
    'tables': "The paper's tables and the solver comparisons",
    'node': 'The node under load',
    'calibration': 'Calibration',
    'startup': 'Start-up',
}
_HEADER = ('# Benchmarks\n\n'
           'Written by `stewart_fk_bench --markdown docs/benchmarks.md` (one section per mode, '
           'each replaced by its latest run), never by hand. Each section names its command '
           'and the machine; compare rows within a table, not across runs.\n')


def _sections(text: str) -> dict:
    found = {}
    for match in re.finditer(r'<!-- bench: (\S+) -->.*?<!-- end: \1 -->', text, re.S):
        found[match.group(1)] = match.group(0)
    return found


def _order(key: str) -> tuple:
    """Sort by mode, then by the variant's number (500_Hz before 2000_Hz), then its name."""
    mode, _, variant = key.partition(':')
    number = re.match(r'[0-9.]+', variant)
    return (list(SECTIONS).index(mode), float(number.group()) if number else 0.0, variant)


def write_section(path: str, key: str, command: str, body: str, variant: str = '') -> None:
    """
    Put one mode's tables into the markdown file ``path``, replacing that mode's last run.

    The other sections stay as they are (but those of a mode no longer in
    :data:`SECTIONS`); the file is made if it does not exist.

    :param variant: a run of the mode kept beside the others (e.g. the rate of --node).
    :raises ValueError: for a key not in :data:`SECTIONS`.
    """
    if key not in SECTIONS:
        raise ValueError(f'key: one of {sorted(SECTIONS)}, got {key!r}')
    try:
        with open(path, encoding='utf-8') as handle:
            sections = _sections(handle.read())
    except FileNotFoundError:
        sections = {}
    # A mode the bench no longer has leaves its section with the next write.
    sections = {name: text for name, text in sections.items()
                if name.partition(':')[0] in SECTIONS}
    name = f'{key}:{variant.replace(" ", "_")}' if variant else key
    title = f'{SECTIONS[key]}, {variant}' if variant else SECTIONS[key]
    sections[name] = (f'<!-- bench: {name} -->\n## {title}\n\n'
                      f'Command: `{command}`\n\n{body.strip()}\n<!-- end: {name} -->')
    text = _HEADER + ''.join(f'\n{sections[k]}\n' for k in sorted(sections, key=_order))
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    partial = f'{path}.partial-{os.getpid()}'
    with open(partial, 'w', encoding='utf-8') as handle:
        handle.write(text)
    os.replace(partial, path)  # a run that fails half-way leaves the last file whole


class Output(list):
    """Print each section as it comes; keep them, in order, for :func:`write_section`."""

    def __call__(self, text: str) -> None:
        """Print ``text`` now and keep it."""
        print(text, flush=True)
        self.append(text)
