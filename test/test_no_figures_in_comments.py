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

"""Measured figures belong in docs/benchmarks.md (written by the bench), not in comments."""

import ast
import io
import pathlib
import re
import tokenize

import pytest

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / 'stewart_fk_node'
# A time or a size with its unit (3 us, 1.45 ms, 219 MB), or an approximate number (~150).
FIGURE = re.compile(r'~\s?\d|\b\d+(\.\d+)?\s?(us|ms|ns|MB|GB|kB)\b')


def _python_prose(text):
    """Return (line, text) of the comments and docstrings of Python source ``text``."""
    out = [(token.start[0], token.string) for token in
           tokenize.generate_tokens(io.StringIO(text).readline)
           if token.type == tokenize.COMMENT]
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            doc = ast.get_docstring(node, clean=False)
            if doc is not None:
                out.append((node.body[0].lineno, doc))
    return out


def _cython_prose(text):
    """Return (line, text) of the comments and triple-quoted strings of a .pyx/.pxd."""
    out = []
    for match in re.finditer(r'"""(.*?)"""|#[^\n]*', text, re.S):
        out.append((text.count('\n', 0, match.start()) + 1, match.group(0)))
    return out


def _figures(path):
    text = path.read_text()
    prose = _python_prose(text) if path.suffix == '.py' else _cython_prose(text)
    return [f'{path.relative_to(PACKAGE.parent)}:{line}: {FIGURE.search(words).group(0)!r}'
            for line, words in prose if FIGURE.search(words)]


def test_no_comment_or_docstring_of_the_package_carries_a_measured_figure():
    sources = [p for p in PACKAGE.rglob('*') if p.suffix in ('.py', '.pyx', '.pxd')]
    assert [found for path in sorted(sources) for found in _figures(path)] == []


@pytest.mark.parametrize('source, found', [
    ('x = 1  # took 1.45 ms here\n', True),
    ('def f():\n    """Cost ~150 per call."""\n', True),
    ('"""The node: 219 MB when ready."""\n', True),
    ("x = f'{t:.1f} us'  # the value's unit\n", False),
    ('"""Every 0.5 s, eq. (23); 2 rho of J+."""\n', False),
])
def test_the_check_sees_figures_in_prose_only(source, found):
    assert any(FIGURE.search(words) for _, words in _python_prose(source)) is found


def test_the_check_reads_cython_comments_and_docstrings():
    text = 'cdef int f():\n    """Fast."""\n    return 1  # about 0.4 us\n'
    assert [line for line, words in _cython_prose(text) if FIGURE.search(words)] == [3]
