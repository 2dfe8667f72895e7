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

"""One cycle without ROS: leg matching, rejects as data, the table's wiring, counting."""

import math

import numpy as np
import pytest
from stewart_fk_node.core import inverse_kinematics, paper_preset
from stewart_fk_node.core.kernel import KernelResult
from stewart_fk_node.params.table import PARAMS
from stewart_fk_node.pipeline import FKPipeline, REJECT_REASONS
from stewart_fk_node.pipeline.threshold import ThresholdControl

NAMES = [f'leg_{i + 1}' for i in range(6)]
POSE = np.array([0.01, -0.02, 0.03, 0.02, -0.01, 0.22])
DISP = inverse_kinematics(paper_preset(), POSE)

# A value other than the default, within the range, for every run-time setting.
CHANGED = {'solver.threshold': 2e-4, 'solver.tolerance': 1e-9, 'solver.max_iterations': 7,
           'solver.jump_threshold': 0.02, 'solver.branch_guard_ratio': 3.0,
           'solver.auto_threshold': True}


def _attribute(pipeline, spec):
    owner, attribute = spec.sets.split('.')
    return getattr(pipeline if owner == 'pipeline' else pipeline.solver, attribute)


@pytest.mark.parametrize('spec', [s for s in PARAMS if s.sets], ids=lambda s: s.name)
def test_each_run_time_setting_reaches_its_attribute_at_start_and_later(spec):
    assert _attribute(FKPipeline({}), spec) == spec.default
    assert _attribute(FKPipeline({spec.name: CHANGED[spec.name]}), spec) == CHANGED[spec.name]
    pipeline = FKPipeline({})
    pipeline.configure(spec.name, CHANGED[spec.name])
    assert _attribute(pipeline, spec) == CHANGED[spec.name]


def test_configure_leaves_what_the_pipeline_does_not_own():
    pipeline = FKPipeline({})
    before = pipeline.solver.threshold_m
    pipeline.configure('diagnostics.period', 5.0)
    pipeline.configure('use_sim_time', True)
    assert pipeline.solver.threshold_m == before


def test_a_value_the_solver_refuses_names_the_attribute():
    with pytest.raises(ValueError, match='tolerance_m'):
        FKPipeline({}).configure('solver.tolerance', -1.0)


def test_the_pipeline_owns_its_threshold_control_instead_of_inheriting_it():
    assert FKPipeline.__bases__ == (object,)
    pipeline = FKPipeline({})
    assert isinstance(pipeline.threshold, ThresholdControl)
    pipeline.configure('solver.threshold', 3e-4)
    assert pipeline.threshold_m == pipeline.threshold.threshold_m == \
        pipeline.solver.threshold_m == 3e-4
    assert not pipeline.auto_threshold and pipeline.threshold.tuner is None


def test_a_new_threshold_restarts_the_tuner_there():
    pipeline = FKPipeline({'solver.auto_threshold': True})
    pipeline.threshold_m = 4e-4
    assert pipeline.auto_threshold
    assert math.isclose(pipeline.threshold_m, 4e-4, rel_tol=0.5)  # snapped to the grid
    pipeline.auto_threshold = False
    pipeline.threshold_m = 3e-5
    assert pipeline.threshold_m == 3e-5


@pytest.mark.parametrize('names, positions, reason, words', [
    (NAMES, list(DISP[:5]) + [math.nan], 'non_finite', 'NaN'),
    (NAMES, list(DISP[:5]) + [-5.0], 'unreachable', 'L0 + L <= 0'),
    (NAMES, list(DISP[:5]), 'wrong_count', '5 positions for 6 names'),
    (NAMES[:5] + ['knee'], list(DISP), 'unknown_names', "['knee']; joint_names expects "),
    (NAMES[:5] + ['leg_1'], list(DISP), 'duplicate_names', 'duplicate'),
    (NAMES[:5], list(DISP[:5]), 'missing_names', "['leg_6']"),
])
def test_a_reject_carries_its_reason_as_data(names, positions, reason, words):
    assert reason in REJECT_REASONS
    pipeline = FKPipeline({})
    assert pipeline.process(NAMES, list(DISP), 1).success
    cycle = pipeline.process(names, positions, 2)
    assert not cycle.success
    assert cycle.reject == reason
    assert words in cycle.message
    assert pipeline.stats.snapshot().rejected_by_reason[reason] == 1
    assert pipeline.solver.previous_pose is None  # the next good input starts cold


def test_the_order_version_changes_whenever_the_leg_order_is_made_or_dropped():
    pipeline = FKPipeline({})
    seen = [pipeline.legs.order_version]
    pipeline.process(NAMES, list(DISP))
    seen.append(pipeline.legs.order_version)
    pipeline.process(NAMES, list(DISP))  # the same names: the cached order holds
    seen.append(pipeline.legs.order_version)
    pipeline.process(NAMES[::-1], list(DISP[::-1]))
    seen.append(pipeline.legs.order_version)
    pipeline.process(['x'] * 6, list(DISP))
    seen.append(pipeline.legs.order_version)
    assert seen[1] > seen[0] and seen[2] == seen[1] and seen[4] > seen[3] > seen[2]
    assert pipeline.legs.matched_names is None


def test_a_converged_kernel_result_is_counted_like_a_solved_cycle():
    pipeline = FKPipeline({})
    for result, stamp_ns, seconds in ((KernelResult(0, 3e-9, 1e-17, 12.5, 0, 2, 1), 10, 2e-5),
                                      ((0, 5e-9, 1e-17, 20.0, 1, 1, 1), 5, 4e-5)):
        assert pipeline.take_kernel_result(result, stamp_ns, seconds) is None
    snapshot = pipeline.stats.snapshot()
    assert (snapshot.solves, snapshot.gnrmd_iterations_max,
            snapshot.simplified_iterations_max) == (2, 1, 2)
    assert snapshot.max_residual_m == 5e-9 and snapshot.condition_max == 20.0
    assert snapshot.stamps_backwards == 1
    assert snapshot.solve_time_max_us == pytest.approx(40.0)


def test_an_aggregate_joint_state_is_solved_when_other_joints_are_ignored():
    names = ['gripper', NAMES[3], NAMES[0], 'wrist', NAMES[5], NAMES[1], NAMES[4], NAMES[2]]
    positions = [0.7, DISP[3], DISP[0], -1.2, DISP[5], DISP[1], DISP[4], DISP[2]]
    refused = FKPipeline({}).process(names, positions, 1)
    assert refused.reject == 'unknown_names'
    assert 'set input.ignore_unknown_joints' in refused.message
    pipeline = FKPipeline({'input.ignore_unknown_joints': True})
    for stamp in (1, 2, 3):  # cold, then warm with the same layout
        cycle = pipeline.process(names, np.array(positions), stamp)
        assert cycle.success, cycle.message
        np.testing.assert_allclose(cycle.result.pose, POSE, atol=1e-7)
    exact = pipeline.process(NAMES, list(DISP), 4)  # the legs alone again
    assert exact.success and np.allclose(exact.result.pose, POSE, atol=1e-7)


@pytest.mark.parametrize('names, reason', [
    (['gripper'] + NAMES[:5], 'missing_names'),
    (['gripper'] + NAMES[:5] + ['leg_1'], 'duplicate_names'),
])
def test_ignoring_other_joints_still_wants_every_leg_once(names, reason):
    pipeline = FKPipeline({'input.ignore_unknown_joints': True})
    cycle = pipeline.process(names, [0.1] * len(names), 1)
    assert cycle.reject == reason


def test_from_params_loads_the_network_that_fits_and_says_why_none_does():
    fits = FKPipeline.from_params({})
    assert fits.initial_guess is not None and fits.guess_note == ''
    assert fits.solver.initial_guess is fits.initial_guess
    other = FKPipeline.from_params({'geometry.base_radius': 0.9})
    assert other.initial_guess is None and other.solver.initial_guess is None
    assert 'trained for geometry' in other.guess_note


def test_the_leg_order_is_made_once_per_change_of_names():
    from stewart_fk_node.pipeline import LegMatcher
    legs = LegMatcher(NAMES, ignore_unknown_joints=True)
    assert legs.match(['wrist'] + NAMES[::-1]) == ('', '')
    assert legs.order == [6, 5, 4, 3, 2, 1] and legs.gather.tolist() == legs.order
    version = legs.order_version
    assert legs.match(['wrist'] + NAMES[::-1]) == ('', '') and legs.order_version == version
    assert legs.leg_rates([9.0, 6, 5, 4, 3, 2, 1]) == [1, 2, 3, 4, 5, 6]
    assert legs.leg_rates([9.0, 6, 5, 4, 3, 2, math.inf]) is None
    assert legs.leg_rates([1.0] * 6) is None  # not one per name
    assert legs.match(NAMES[:5])[0] == 'missing_names' and legs.matched_names is None
    assert legs.order_version == version + 1
