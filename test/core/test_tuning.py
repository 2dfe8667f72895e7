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

"""The self-tuning threshold settles near the best fixed threshold on several motions."""

import numpy as np
import pytest
from stewart_fk_node.core import FKSolver, paper_preset
from stewart_fk_node.core.trajectories import sample
from stewart_fk_node.core.tuning import (AutoThreshold, calibrate, GRID_MAX_M, GRID_MIN_M,
                                         ThresholdTuner, work_s)
from stewart_fk_node.params.table import defaults
from stewart_fk_node.pipeline import FKPipeline

GEOMETRY = paper_preset()
COSTS = (1.0, 4.0)  # a step, a factorization: the ratio measured here (~4 us vs ~16 us)


def _cost(result):
    return work_s(COSTS, result.iterations, result.factorizations)


def _fixed(inputs, threshold):
    solver = FKSolver(GEOMETRY, threshold_m=threshold)
    return np.mean([_cost(solver.solve(d)) for d in inputs])


@pytest.mark.parametrize('trajectory, within', [
    ('eq23', 1.10), ('actuators_1_3', 1.10), ('all_axes', 1.10),
    # Jumps every 0.5 s, still between: the work is the cold starts', which no threshold
    # changes, and windows that hold a jump score worse whatever was tried in them.
    ('steps', 1.20)])
def test_tuner_settles_near_the_work_of_the_best_fixed_threshold(trajectory, within):
    inputs = [tuple(r) for r in sample(trajectory, GEOMETRY,
                                       np.arange(0.0, 20.0, 0.002))[0].tolist()]
    best = min(_fixed(inputs, th) for th in (1e-5, 1e-4, 2.5e-4, 5e-4, 1e-3, 2e-3, 4e-3, 8e-3))
    solver = FKSolver(GEOMETRY)
    auto = AutoThreshold(solver, COSTS)
    costs = []
    for d in inputs:
        result = solver.solve(d)
        assert result.success
        costs.append(auto.record(result.iterations, result.factorizations))
    tuner = auto.tuner
    settled = np.mean(costs[len(costs) // 2:])
    assert settled <= within * best, (settled, best, tuner.best_m)
    assert GRID_MIN_M <= tuner.best_m <= GRID_MAX_M


def test_tuner_arguments_validated():
    with pytest.raises(ValueError, match='initial_m'):
        ThresholdTuner(0.0)
    with pytest.raises(ValueError, match='window'):
        ThresholdTuner(1e-4, window=2)


def test_calibration_times_a_step_and_a_factorization():
    step, factorization = calibrate(FKSolver(GEOMETRY), GEOMETRY.workspace_centre, 50)
    # The code floors each at 1e-9 s: a real step (six legs) takes well over 10 ns.
    assert 1e-8 < step < factorization < 1e-3


def test_pipeline_tunes_when_asked_and_stops_when_told():
    values = defaults()
    values['solver.auto_threshold'] = True
    pipeline = FKPipeline(values)
    assert pipeline.auto_threshold
    inputs = sample('eq23', GEOMETRY, np.arange(0.0, 6.0, 0.002))[0]
    names = pipeline.joint_names
    seen = set()
    for d in inputs:
        assert pipeline.process(names, d.tolist()).success
        seen.add(pipeline.solver.threshold_m)
    assert len(seen) > 1 and pipeline.solver.threshold_m > 1e-4
    pipeline.configure('solver.auto_threshold', False)
    assert not pipeline.auto_threshold
    fixed = pipeline.solver.threshold_m
    for d in inputs[:500]:
        pipeline.process(names, d.tolist())
    assert pipeline.solver.threshold_m == fixed
