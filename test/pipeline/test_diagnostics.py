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

"""The diagnostics' keys are the documented ones, in the documented order."""

import math

from stewart_fk_node.core import inverse_kinematics, paper_preset
from stewart_fk_node.pipeline import FAILURE_STATUSES, FKPipeline, REJECT_REASONS
from stewart_fk_node.pipeline.diagnostics import (DIAGNOSTIC_FIELDS, diagnostic_fields, LEVEL_OK,
                                                  LEVEL_STALE, LEVEL_WARN, STATS_FIELDS,
                                                  stats_fields, STATS_KEYS)
from stewart_fk_node.pipeline.statistics import PeriodStats

NAMES = [f'leg_{i + 1}' for i in range(6)]


def _expanded():
    keys = []
    for key, _ in DIAGNOSTIC_FIELDS:
        if key == 'failures.<status>':
            keys += [f'failures.{s}' for s in FAILURE_STATUSES]
        elif key == 'rejected.<reason>':
            keys += [f'rejected.{r}' for r in REJECT_REASONS]
        else:
            keys.append(key)
    return keys


def _period():
    pipeline = FKPipeline({})
    disp = inverse_kinematics(paper_preset(), [0.01, 0.0, 0.0, 0.0, 0.0, 0.2])
    pipeline.process(NAMES, list(disp), 1)
    pipeline.process(NAMES, [math.nan] * 6, 2)
    return pipeline


def test_the_period_figures_and_the_diagnostics_keys_are_one_vocabulary():
    settings = {'input_rate_hz', 'threshold_m', 'tolerance_m', 'auto_threshold',
                'stamp_source'}  # of the period and the node, not counted
    keys = [key for key, _ in DIAGNOSTIC_FIELDS if '.<' not in key and key not in settings]
    fields = [field for field in PeriodStats._fields
              if field not in ('failures_by_status', 'rejected_by_reason', 'last_message')]
    assert keys == fields
    stats = _period().stats.snapshot()
    _, _, values = diagnostic_fields(stats, 1.0, 0.1, 1.0, 1e-4, 1e-8)
    by_key = dict(values)
    for field in fields:  # each key's value is its field's, formatted (us to 0.1)
        assert math.isclose(float(by_key[field]), getattr(stats, field), rel_tol=1e-3,
                            abs_tol=0.05), field
    assert {k: int(v) for k, v in values if k.startswith('failures.')} == {
        f'failures.{k}': v for k, v in stats.failures_by_status.items()}
    assert {k: int(v) for k, v in values if k.startswith('rejected.')} == {
        f'rejected.{k}': v for k, v in stats.rejected_by_reason.items()}


def test_diagnostic_keys_are_the_documented_ones_in_order():
    snapshot = _period().stats.snapshot()
    level, message, values = diagnostic_fields(snapshot, 1.0, 0.1, 1.0, 1e-4, 1e-8)
    assert [key for key, _ in values] == _expanded()
    assert level == LEVEL_WARN
    assert message.startswith('0 failed, 1 rejected of 2 inputs (non_finite): ')
    assert dict(values)['rejected.non_finite'] == '1' and dict(values)['solves'] == '1'


def test_the_status_is_stale_without_input_and_ok_when_all_solved():
    pipeline = FKPipeline({})
    snapshot = pipeline.stats.snapshot()
    assert diagnostic_fields(snapshot, 1.0, None, 1.0, 1e-4, 1e-8)[:2] == (
        LEVEL_STALE, 'no input yet')
    disp = inverse_kinematics(paper_preset(), [0.0, 0.0, 0.0, 0.0, 0.0, 0.2])
    pipeline.process(NAMES, list(disp), 1)
    level, message, _ = diagnostic_fields(pipeline.stats.snapshot(), 1.0, 0.1, 1.0, 1e-4,
                                          1e-8)
    assert (level, message) == (LEVEL_OK, '1 poses solved')


# The ~/solver_stats keys users read (the README's table), written out here on purpose: a
# change to the table in the code must be a change to this contract too.
DOCUMENTED_STATS_KEYS = ('iterations', 'gnrmd_iterations', 'simplified_iterations',
                         'factorizations', 'solve_time_us', 'residual_max_m', 'cold_start',
                         'guess', 'threshold_m', 'condition', 'jump')


def test_stats_values_follow_the_documented_keys():
    assert STATS_KEYS == DOCUMENTED_STATS_KEYS
    assert [key for key, _ in STATS_FIELDS] == list(DOCUMENTED_STATS_KEYS)
    pipeline = FKPipeline({})
    disp = inverse_kinematics(paper_preset(), [0.0, 0.01, 0.0, 0.0, 0.0, 0.2])
    ok, message, fields = stats_fields(pipeline.process(NAMES, list(disp), 1), 1e-4)
    assert ok and message == 'converged' and len(fields) == len(STATS_KEYS)
    named = dict(zip(STATS_KEYS, fields))
    assert named['cold_start'] == 'True' and named['guess'] in ('network', 'centre')
    assert named['threshold_m'] == '0.0001' and float(named['residual_max_m']) < 1e-8
    ok, message, fields = stats_fields(pipeline.process(NAMES, [0.1] * 5, 2), 1e-4)
    assert not ok and message.startswith('rejected (wrong_count): ')
    assert fields == ('',) * len(STATS_KEYS)
