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
ROS 2 ``--params-file`` YAML, read as rcl reads it, for the node of one fully qualified name.

Every executable reads the node's parameters through :func:`read_params_file`, so a file
means the same to the sim, the demo, replay, train and ``--check-params`` as to the node:

- sections apply by fully qualified node name, with rcl's wildcards (``/**`` any number of
  namespace levels, ``/*`` one; a key without a leading slash gets one), in file order;
- scalars are typed as rcl_yaml_param_parser types them (``5e-5`` is a double there, while
  PyYAML reads a string; quoted scalars are strings; ``[]`` leaves a parameter unset);
- names rclpy owns (``use_sim_time``, ``qos_overrides.*``, ...) pass through; names nobody
  declares are listed, as rclpy ignores them;
- a name given twice in one section (a repeated key, or ``a.b`` beside ``a: {b: ...}``)
  takes the last value, as rcl does, and is listed with both lines to be warned about.
"""

from __future__ import annotations

from dataclasses import dataclass
import re
import sys
from typing import Any, Callable, Dict, Iterator, List, NamedTuple, Optional, Tuple

from .table import BY_NAME, check_limits, check_value, NODE_NAME

# Parameters every rclpy node declares itself, or that rclpy declares for QoS overriding.
RCLPY_PARAMETERS = ('use_sim_time', 'start_type_description_service')
QOS_OVERRIDES_PREFIX = 'qos_overrides.'
DEFAULT_NODE_NAME = '/' + NODE_NAME

_TRUE = ('Y', 'y', 'yes', 'Yes', 'YES', 'true', 'True', 'TRUE', 'on', 'On', 'ON')
_FALSE = ('N', 'n', 'no', 'No', 'NO', 'false', 'False', 'FALSE', 'off', 'Off', 'OFF')
# strtol(value, &end, 0) taking the whole text: decimal, 0x hex or 0 octal, optional sign.
_INT = re.compile(r'\s*[+-]?(0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*)')
# strtod taking the whole text (decimal forms, inf, nan).
_FLOAT = re.compile(r'\s*[+-]?((\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|inf(inity)?|nan)',
                    re.IGNORECASE)
_KIND_OF = {bool: 'bool', int: 'int', float: 'double', str: 'string'}


class Duplicate(NamedTuple):
    """A parameter name given twice in one section: where first, where again (1-based)."""

    section: str
    name: str
    first_line: int
    line: int


@dataclass(frozen=True)
class ParamsFile:
    """
    What a parameters file gives the node of one fully qualified name.

    :ivar path: the file.
    :ivar node_name: the fully qualified node name it was read for (``/ns/name``).
    :ivar sections: every section key of the file, in file order.
    :ivar applied: the sections that apply to ``node_name``.
    :ivar values: the table's parameters the applied sections set, checked against the table.
    :ivar passthrough: rclpy's own parameters they set (``use_sim_time``, ``qos_overrides.*``).
    :ivar unknown: names they set that neither the table nor rclpy has: the node ignores them.
    :ivar duplicates: names given twice in one section of the file (any section), each as
        :class:`Duplicate`: the last value stands, as in rcl.
    """

    path: str
    node_name: str
    sections: Tuple[str, ...]
    applied: Tuple[str, ...]
    values: Dict[str, Any]
    passthrough: Dict[str, Any]
    unknown: Tuple[str, ...]
    duplicates: Tuple['Duplicate', ...] = ()

    def duplicate_warnings(self) -> List[str]:
        """Return one warning per name given twice in a section (none: an empty list)."""
        return [f'params file {self.path!r}: {d.name} is given twice in section {d.section} '
                f'(lines {d.first_line} and {d.line}): the value of line {d.line} is used, '
                'as rcl uses the last' for d in self.duplicates]

    def stray_warning(self) -> Optional[str]:
        """Return the warning for a file none of whose sections applies, else None."""
        if self.applied:
            return None
        return (f'params file {self.path!r}: no section applies to {self.node_name} (it has '
                f'{", ".join(self.sections) or "none"}): key it /**: or '
                f'{self.node_name}:, or give the node that name')

    def unknown_warning(self) -> Optional[str]:
        """Return the warning for names no parameter of the node has (typos?), else None."""
        if not self.unknown:
            return None
        return (f'params file {self.path!r}: not parameters of {self.node_name} (ignored, as '
                f'rclpy ignores them): {", ".join(self.unknown)}')

    def require_section(self) -> 'ParamsFile':
        """
        Return self when a section applies.

        :raises ValueError: naming the file and its sections, when none applies.
        """
        warning = self.stray_warning()
        if warning:
            raise ValueError(warning)
        return self


def fully_qualified(name: str) -> str:
    """
    Return a node name as ``/ns/name`` (``stewart_fk_node`` -> ``/stewart_fk_node``).

    :raises ValueError: naming ``node_name``, for an empty name or one ending in a slash.
    """
    if not name or name.endswith('/'):
        raise ValueError(f'node_name: a node name such as /robot1/{NODE_NAME}, got {name!r}')
    return name if name.startswith('/') else '/' + name


def section_applies(key: str, node_name: str) -> bool:
    """Whether section ``key`` applies to the node ``node_name`` (fully qualified), as in rcl."""
    pattern = key if key.startswith('/') else '/' + key
    regex = ''
    i = 0
    while i < len(pattern):
        if pattern.startswith('/**', i):
            regex += r'(/\w+)*'
            i += 3
        elif pattern.startswith('/*', i):
            regex += r'(/\w+)'
            i += 2
        else:
            regex += re.escape(pattern[i])
            i += 1
    return re.fullmatch(regex, node_name) is not None


def read_params_file(path: str, node_name: str = DEFAULT_NODE_NAME) -> ParamsFile:
    """
    Read the parameters ``path`` gives the node ``node_name``.

    :raises ValueError: naming the file, and the parameter where one is wrong (a type or a
        value rclpy or the table refuses).
    """
    node_name = fully_qualified(node_name)
    document = _compose(path)
    sections: List[str] = []
    applied: List[str] = []
    flat: Dict[str, Any] = {}
    duplicates: List[Duplicate] = []
    for key_node, body in document.value:
        key = _scalar_text(path, key_node, 'a node name')
        sections.append(key)
        duplicates += _duplicates(key, body)
        if not section_applies(key, node_name):
            continue
        applied.append(key)
        params = _ros_parameters(path, key, body)
        if params is not None:
            _flatten(path, params, '', flat)
    values: Dict[str, Any] = {}
    passthrough: Dict[str, Any] = {}
    unknown: List[str] = []
    for name, value in flat.items():
        if name in BY_NAME:
            if value is not None:  # [] leaves it unset: the table's default
                values[name] = _checked(path, name, value)
        elif name in RCLPY_PARAMETERS or name.startswith(QOS_OVERRIDES_PREFIX):
            passthrough[name] = value
        else:
            unknown.append(name)
    return ParamsFile(path, node_name, tuple(sections), tuple(applied), values, passthrough,
                      tuple(unknown), tuple(duplicates))


def load_params_file(path: str, node_name: str = DEFAULT_NODE_NAME,
                     warn: Optional[Callable[[str], None]] = None) -> Dict[str, Any]:
    """
    Return the table's parameters ``path`` sets for ``node_name``; a section must apply.

    :param warn: called with each of :meth:`ParamsFile.duplicate_warnings`, and with
        :meth:`ParamsFile.unknown_warning` when the file sets names the node does not have.
    :raises ValueError: naming the file (no section applies) or the parameter.
    """
    given = read_params_file(path, node_name).require_section()
    if warn is not None:
        for warning in given.duplicate_warnings():
            warn(warning)
        if given.unknown:
            warn(given.unknown_warning())
    return dict(given.values)


def warn_on_stderr(prog: str) -> Callable[[str], None]:
    """Return a ``warn`` for :func:`load_params_file` printing ``PROG: warning: ...``."""
    def warn(text: str) -> None:
        print(f'{prog}: warning: {text}', file=sys.stderr)
    return warn


def _compose(path: str):
    import yaml
    try:
        with open(path, encoding='utf-8') as handle:
            document = yaml.compose(handle, Loader=yaml.SafeLoader)
    except OSError as exc:
        raise ValueError(f'params file {path!r}: {exc.strerror}') from None
    except yaml.YAMLError as exc:
        raise ValueError(f'params file {path!r}: not valid YAML ({exc})') from None
    if not isinstance(document, yaml.MappingNode):
        raise ValueError(f'params file {path!r}: expected a mapping of node names')
    return document


def _scalar_text(path: str, node, what: str) -> str:
    import yaml
    if not isinstance(node, yaml.ScalarNode):
        raise ValueError(f'params file {path!r}: {what} must be a plain name')
    return node.value


def _duplicates(section: str, body) -> List[Duplicate]:
    """Return the names given twice under ``section``'s ros__parameters, in file order."""
    import yaml
    seen: Dict[str, int] = {}
    found: List[Duplicate] = []
    if not isinstance(body, yaml.MappingNode):
        return found  # _ros_parameters says what is wrong, where the section applies
    for name_node, params in body.value:
        if getattr(name_node, 'value', None) != 'ros__parameters' or \
                not isinstance(params, yaml.MappingNode):
            continue
        for name, line in _names_and_lines(params, ''):
            if name in seen:
                found.append(Duplicate(section, name, seen[name], line))
            seen[name] = line
    return found


def _names_and_lines(mapping, prefix: str) -> Iterator[Tuple[str, int]]:
    """Yield each flattened parameter name of ``mapping`` with its 1-based line."""
    import yaml
    for name_node, value in mapping.value:
        name = prefix + str(getattr(name_node, 'value', ''))
        if isinstance(value, yaml.MappingNode):
            yield from _names_and_lines(value, name + '.')
        else:
            yield name, name_node.start_mark.line + 1


def _ros_parameters(path: str, key: str, body):
    import yaml
    if isinstance(body, yaml.MappingNode):
        for name_node, params in body.value:
            if _scalar_text(path, name_node, 'a key') == 'ros__parameters':
                if not isinstance(params, yaml.MappingNode):
                    break
                return params
    raise ValueError(f'params file {path!r}: {key} has no ros__parameters')


def _flatten(path: str, mapping, prefix: str, out: Dict[str, Any]) -> None:
    import yaml
    for name_node, value in mapping.value:
        name = prefix + _scalar_text(path, name_node, 'a parameter name')
        if isinstance(value, yaml.MappingNode):
            _flatten(path, value, name + '.', out)
        elif isinstance(value, yaml.SequenceNode):
            out[name] = _sequence(path, name, value)
        else:
            out[name] = rcl_scalar(value.value, value.style in ("'", '"'))


def _sequence(path: str, name: str, node) -> Optional[list]:
    import yaml
    items = []
    for item in node.value:
        if not isinstance(item, yaml.ScalarNode):
            raise ValueError(f'params file {path!r}: {name}: a list of plain values')
        items.append(rcl_scalar(item.value, item.style in ("'", '"')))
    if not items:
        return None
    if len({type(v) for v in items}) > 1:
        # rcl refuses the whole file ("Sequence should be of same type").
        raise ValueError(f'params file {path!r}: {name}: values of one type, got {items!r}')
    return items


def rcl_scalar(text: str, quoted: bool = False) -> Any:
    """Return a scalar typed as rcl_yaml_param_parser types it: bool, int, float or str."""
    if quoted:
        return text
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    match = _INT.fullmatch(text)
    if match:  # strtol's base 0: 0x.. hex, 0.. octal, else decimal
        digits = match.group(1)
        base = 16 if digits[:2] in ('0x', '0X') else 8 if len(digits) > 1 and digits[0] == '0' \
            else 10
        return int(text.strip(), base)
    if _FLOAT.fullmatch(text):
        return float(text)
    return text


def _checked(path: str, name: str, value: Any) -> Any:
    """Return ``value`` for the table's ``name``, or raise rclpy's refusal as a ValueError."""
    spec = BY_NAME[name]
    kind = _KIND_OF[type(value[0])] + '[]' if isinstance(value, list) else \
        _KIND_OF[type(value)]
    if kind != spec.kind:
        raise ValueError(f'params file {path!r}: {name}: must be {spec.kind}, got {value!r} '
                         f'({kind}; write 1.0, not 1, for a double)')
    problem = check_value(name, value) or check_limits(name, value)
    if problem:
        raise ValueError(f'params file {path!r}: {problem}')
    return value
