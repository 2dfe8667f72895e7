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

"""The parameter table without ROS: values, checks, params files and the geometry."""

import inspect

import numpy as np
import pytest
from stewart_fk_node.core import FKSolver, inverse_kinematics, paper_preset
from stewart_fk_node.params.table import (BY_NAME, check_limits, check_value, defaults,
                                          geometry_from_params, merged, PARAMS)
from stewart_fk_node.pipeline import FKPipeline

RUNTIME = [spec for spec in PARAMS if spec.sets]


def test_every_run_time_parameter_names_what_it_sets():
    assert {spec.name for spec in RUNTIME} == {
        spec.name for spec in PARAMS if not spec.read_only and spec.name.startswith('solver.')}
    pipeline = FKPipeline({})
    for spec in RUNTIME:
        owner, attribute = spec.sets.split('.')
        target = pipeline if owner == 'pipeline' else pipeline.solver
        assert owner in ('pipeline', 'solver'), spec.name
        descriptor = getattr(type(target), attribute)  # settable: a data descriptor
        assert hasattr(descriptor, '__set__') and hasattr(descriptor, '__get__'), spec.sets
        if isinstance(descriptor, property):
            assert descriptor.fset is not None, spec.sets


def test_the_solver_defaults_are_the_tables():
    signature = inspect.signature(FKSolver)
    arguments = {spec.sets.split('.')[1]: spec.default for spec in RUNTIME}
    assert set(arguments) - set(signature.parameters) == {'auto_threshold'}
    for name, default in arguments.items():
        if name in signature.parameters:
            assert signature.parameters[name].default == default, name


@pytest.mark.parametrize('name, value, problem', [
    ('solver.threshold', float('nan'), 'must be finite'),
    ('workspace.min', [0.0] * 5 + [float('inf')], 'must hold finite values'),
    ('input.length_stddev', [], 'one or n values'),
    ('input.length_stddev', [-1e-5], 'one or n values'),
    ('input.length_mode', 'inches', "one of ('displacement', 'length')"),
])
def test_check_value_says_what_a_descriptor_cannot(name, value, problem):
    assert problem in check_value(name, value)
    assert check_value(name, value).startswith(f'{name}: ')  # '<parameter>: <why>'


@pytest.mark.parametrize('name', ['use_sim_time',
                                  'qos_overrides./joint_states.subscription.depth'])
def test_names_the_table_does_not_own_pass(name):
    assert check_value(name, 5) is None
    assert check_limits(name, -1) is None


def test_check_limits_is_the_descriptor_range():
    spec = BY_NAME['solver.max_iterations']
    assert check_limits(spec.name, spec.limits[0]) is None
    assert check_limits(spec.name, spec.limits[1]) is None
    assert 'must be in [1, 1000], got 0' in check_limits(spec.name, 0)


def test_merged_refuses_unknown_names_and_values_out_of_range():
    with pytest.raises(ValueError, match="unknown parameter 'solver.speed'"):
        merged({'solver.speed': 1.0})
    with pytest.raises(ValueError, match='solver.tolerance: must be in'):
        merged({'solver.tolerance': 1.0})
    assert merged({'solver.tolerance': 1e-9})['solver.tolerance'] == 1e-9


def test_geometry_from_params_explicit_points_equal_the_preset():
    preset = paper_preset()
    values = defaults()
    values.update({'geometry.base_points': preset.base_points.ravel().tolist(),
                   'geometry.platform_points': preset.platform_points.ravel().tolist(),
                   'geometry.home_lengths': preset.home_lengths.tolist()})
    geometry = geometry_from_params(values)
    pose = np.array([0.02, -0.01, 0.03, 0.01, 0.02, 0.2])
    np.testing.assert_allclose(inverse_kinematics(geometry, pose),
                               inverse_kinematics(preset, pose), atol=1e-15)
    assert geometry.fingerprint() == preset.fingerprint()


@pytest.mark.parametrize('overrides, name', [
    ({'geometry.base_points': [0.0] * 18}, 'must be given together'),
    ({'geometry.base_points': [0.0] * 17, 'geometry.platform_points': [0.0] * 18,
      'geometry.home_lengths': [0.7] * 6}, 'geometry.base_points'),
    ({'workspace.min': [0.0] * 5}, 'workspace.min'),
    ({'geometry.home_length': -1.0}, 'geometry.home_length: must be a finite value > 0'),
])
def test_geometry_errors_name_the_parameter(overrides, name):
    values = defaults()
    values.update(overrides)
    with pytest.raises(ValueError, match=name):
        geometry_from_params(values)
