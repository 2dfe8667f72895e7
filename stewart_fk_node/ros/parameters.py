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

"""The parameter table on a node: declared with its descriptors, checked on every set."""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType, SetParametersResult)
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter

from ..params.file import read_params_file
from ..params.table import check_value, default_joint_names, defaults, PARAMS, ParamSpec

_TYPES = {
    'double': (ParameterType.PARAMETER_DOUBLE, Parameter.Type.DOUBLE),
    'int': (ParameterType.PARAMETER_INTEGER, Parameter.Type.INTEGER),
    'bool': (ParameterType.PARAMETER_BOOL, Parameter.Type.BOOL),
    'string': (ParameterType.PARAMETER_STRING, Parameter.Type.STRING),
    'double[]': (ParameterType.PARAMETER_DOUBLE_ARRAY, Parameter.Type.DOUBLE_ARRAY),
    'int[]': (ParameterType.PARAMETER_INTEGER_ARRAY, Parameter.Type.INTEGER_ARRAY),
    'string[]': (ParameterType.PARAMETER_STRING_ARRAY, Parameter.Type.STRING_ARRAY),
}


def descriptor_of(spec: ParamSpec) -> ParameterDescriptor:
    constraints = spec.constraints or (
        'one of: ' + ', '.join(spec.choices) if spec.choices else '')
    descriptor = ParameterDescriptor(name=spec.name, type=_TYPES[spec.kind][0],
                                     description=spec.description, read_only=spec.read_only,
                                     additional_constraints=constraints)
    if spec.limits is not None and spec.kind == 'double':
        descriptor.floating_point_range = [FloatingPointRange(
            from_value=float(spec.limits[0]), to_value=float(spec.limits[1]), step=0.0)]
    elif spec.limits is not None and spec.kind == 'int':
        descriptor.integer_range = [IntegerRange(
            from_value=int(spec.limits[0]), to_value=int(spec.limits[1]), step=1)]
    return descriptor


def _declare_one(node: Node, spec: ParamSpec, default: Any) -> Any:
    descriptor = descriptor_of(spec)
    try:
        if isinstance(default, list) and not default:
            return _declare_empty_list(node, spec, descriptor)
        value = node.declare_parameter(spec.name, default, descriptor).value
    except (rclpy.exceptions.InvalidParameterValueException,
            rclpy.exceptions.InvalidParameterTypeException) as exc:
        # An override out of the descriptor's range or of another type: a configuration
        # error naming the parameter, not a traceback.
        reason = str(exc.args[0]).removesuffix(f': {spec.name}')
        raise ValueError(f'{spec.name}: {reason}') from None
    return list(value) if isinstance(value, (list, tuple)) or hasattr(value, 'tolist') \
        else value


def _declare_empty_list(node: Node, spec: ParamSpec, descriptor: ParameterDescriptor) -> list:
    """
    Declare a list parameter whose default is empty, with a typed value.

    rclpy types a default from its value, and ``[]`` has none; declared by type alone the
    parameter stays unset, and rclpy answers a request for every parameter at once (``ros2
    param dump``) with nothing. So: declared by type (a params file's list wins; its ``[]``
    is untyped and leaves it unset), given a typed ``[]`` if still unset, then made
    read-only by its descriptor.
    """
    writable = ParameterDescriptor()
    writable.type = descriptor.type
    node.declare_parameter(spec.name, _TYPES[spec.kind][1], writable)
    try:
        value = list(node.get_parameter(spec.name).value)
    except rclpy.exceptions.ParameterUninitializedException:
        value = []
        node.set_parameters([Parameter(spec.name, _TYPES[spec.kind][1], value)])
    node.set_descriptor(spec.name, descriptor)
    return value


def declare_from_table(node: Node, prefixes: Sequence[str] = ('',),
                       given: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """
    Declare the table's parameters whose names start with one of ``prefixes``.

    :param given: values to declare instead of the table's defaults (the node's own
        overrides, e.g. from ``--params-file``, still win).
    :return: every parameter's value (defaults for those not declared).
    """
    given = given or {}
    values = defaults()
    wanted = [spec for spec in PARAMS if spec.name.startswith(tuple(prefixes))]
    for spec in wanted:
        if spec.name != 'joint_names':  # its default depends on the number of legs
            values[spec.name] = _declare_one(node, spec, given.get(spec.name, spec.default))
    for spec in wanted:
        if spec.name == 'joint_names':
            n_legs = len(values['geometry.home_lengths']) or 6
            values[spec.name] = _declare_one(
                node, spec, given.get(spec.name, default_joint_names(n_legs)))
    return values


def check_parameters(parameters: List[Parameter]) -> SetParametersResult:
    """Refuse what a descriptor cannot say (:func:`params.check_value`): the on-set callback."""
    for parameter in parameters:
        problem = check_value(parameter.name, parameter.value)
        if problem:
            return SetParametersResult(successful=False, reason=problem)
    return SetParametersResult(successful=True)


def report_params_file(node: Node, path: str) -> None:
    """
    Warn about a ``--params-file`` that gives ``node`` nothing (a namespace it misses).

    Also about names it gives twice in a section and names the node does not have.
    """
    try:
        given = read_params_file(path, node.get_fully_qualified_name())
    except ValueError as exc:  # rcl took it, so this is what rcl reads otherwise
        node.get_logger().warning(str(exc))
        return
    for duplicate in given.duplicate_warnings():
        node.get_logger().warning(duplicate)
    warning = given.stray_warning()
    if warning:
        node.get_logger().warning(warning + '; running with the defaults')
    elif given.unknown:
        node.get_logger().warning(given.unknown_warning())
