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

"""Solvers: accuracy from cold starts, every status, and the state carried across cycles."""

import math
import re

from geometries import irregular, seven_legs
import numpy as np
import pytest
from stewart_fk_node.core import (FKSolver, inverse_kinematics, jacobian, Method,
                                  paper_preset, solve_once, Status)
from stewart_fk_node.core import kernel
from stewart_fk_node.core.cold_start import ColdStarts
from stewart_fk_node.core.geometry import Geometry
from stewart_fk_node.core.kernel import KernelResult
from stewart_fk_node.core.results import FKResult, Jump, StartSource, warm_result
from stewart_fk_node.core.settings import SolverSettings
from stewart_fk_node.core.trajectories import sample


@pytest.mark.parametrize('make', [paper_preset, lambda: irregular(11), lambda: irregular(12)],
                         ids=['paper', 'irregular_a', 'irregular_b'])
def test_fk_of_ik_recovers_10k_random_poses_from_cold_start(make):
    geometry = make()
    rng = np.random.default_rng(2026)
    poses = geometry.random_poses(10_000, rng)
    inputs = inverse_kinematics(geometry, poses)
    # A pose error of 1e-9 needs a residual well below it: tolerance 1e-11 m here.
    solver = FKSolver(geometry, tolerance_m=1e-11, warm_start=False)
    worst = 0.0
    for pose, disp in zip(poses, inputs):
        result = solver.solve(disp)
        assert result.status is Status.CONVERGED, (pose, result)
        assert result.cold_start
        worst = max(worst, float(np.max(np.abs(np.asarray(result.pose) - pose))))
    assert worst < 1e-9


def test_default_tolerance_is_a_residual_bound():
    geometry = paper_preset()
    rng = np.random.default_rng(7)
    for pose in geometry.random_poses(200, rng):
        result = solve_once(geometry, inverse_kinematics(geometry, pose))
        assert result.success
        residual = inverse_kinematics(geometry, np.asarray(result.pose)) \
            - inverse_kinematics(geometry, pose)
        assert np.max(np.abs(residual)) < 1e-8
        assert result.residual_max_m == pytest.approx(np.max(np.abs(residual)), abs=1e-15)


def test_seven_leg_redundant_platform():
    geometry = seven_legs()
    rng = np.random.default_rng(8)
    for pose in geometry.random_poses(300, rng):
        result = solve_once(geometry, inverse_kinematics(geometry, pose), tolerance_m=1e-11)
        assert result.success, result
        np.testing.assert_allclose(result.pose, pose, atol=1e-9)


@pytest.mark.parametrize('method', list(Method))
def test_every_method_tracks_the_eq23_motion(method):
    geometry = paper_preset()
    disp, poses = sample('eq23', geometry, np.arange(0.0, 2.0, 0.002))
    solver = FKSolver(geometry, method=method)
    for d, pose in zip(disp, poses):
        result = solver.solve(d)
        assert result.success, result
        np.testing.assert_allclose(result.pose, pose, atol=1e-7)


@pytest.mark.parametrize('bad, reason', [
    ([0.1] * 5, 'expected 6 values'),
    ([0.1] * 7, 'expected 6 values'),
    ([0.1] * 5 + [float('nan')], 'NaN or infinite'),
    ([0.1] * 5 + [float('inf')], 'NaN or infinite'),
    ([0.1] * 5 + [-0.8], 'L0 \\+ L <= 0'),
    (['a'] * 6, 'expected numbers'),
    (None, 'expected numbers'),
])
def test_invalid_input_is_a_status(bad, reason):
    solver = FKSolver(paper_preset())
    assert solver.solve([0.1] * 6).success
    result = solver.solve(bad)
    assert result.status is Status.INVALID_INPUT
    assert not result.success
    assert re.search(reason, result.message), result.message
    # the state is dropped: the next good input is a cold start
    assert solver.previous_pose is None
    again = solver.solve([0.1] * 6)
    assert again.success and again.cold_start


@pytest.mark.parametrize('warm', [True, False], ids=['after_a_solve', 'first'])
def test_a_value_too_large_to_solve_is_invalid_input_warm_or_cold(warm):
    solver = FKSolver(paper_preset())
    if warm:
        assert solver.solve(np.full(6, 0.1)).success
    result = solver.solve(np.full(6, 1e300))  # its squares overflow
    assert result.status is Status.INVALID_INPUT and result.input_error == 'unreachable'
    assert 'too large' in result.message


def test_max_iterations_status():
    geometry = paper_preset()
    pose = geometry.workspace_max * 0.9
    result = solve_once(geometry, inverse_kinematics(geometry, pose), max_iterations=1)
    assert result.status is Status.MAX_ITERATIONS
    assert result.iterations == 1
    assert 'no convergence in 1 iterations' in result.message


def _vertical_legs() -> Geometry:
    # All legs vertical at P = 0: dL/dx = dL/dy = 0 there, so J is singular.
    angles = np.radians([0, 50, 120, 170, 240, 290])
    ring = np.c_[0.5 * np.cos(angles), 0.5 * np.sin(angles), np.zeros(6)]
    base = ring - [0.0, 0.0, 0.6]
    g = paper_preset()
    return Geometry(base, ring, np.full(6, 0.6), g.workspace_min, g.workspace_max)


def test_singular_status():
    geometry = _vertical_legs()
    result = solve_once(geometry, np.full(6, 0.05), start_pose=np.zeros(6))
    assert result.status is Status.SINGULAR
    assert 'singular Jacobian' in result.message


def test_no_descent_status_on_inconsistent_redundant_lengths():
    # Seven legs whose lengths no pose fits: GNRMD reaches the least-squares point, where the
    # pseudoinverse step no longer lowers ||F||.
    geometry = seven_legs()
    disp = inverse_kinematics(geometry, np.array([0.0, 0, 0, 0, 0, 0.2]))
    disp[6] += 0.05
    result = solve_once(geometry, disp, max_iterations=50)
    assert result.status is Status.NO_DESCENT
    assert 'no descent' in result.message
    assert result.residual_max_m > 1e-3


def test_outside_workspace_status_for_the_mirror_image():
    geometry = paper_preset()
    disp = inverse_kinematics(geometry, np.array([0.0, 0, 0, 0, 0, 0.2]))
    # Start near the platform mirrored below the base: Newton converges to that mode.
    mirror = np.array([0.0, 0, 0, 0, 0, 2 * geometry.base_points[0, 2] - 0.2])
    result = solve_once(geometry, disp, start_pose=mirror)
    assert result.status is Status.OUTSIDE_WORKSPACE
    assert result.residual_max_m < 1e-8
    assert 'assembly mode' in result.message
    assert 'heave -1.' in result.message and '< workspace.min 0 m' in result.message


@pytest.mark.parametrize('network', [False, True], ids=['centre', 'network'])
def test_a_platform_outside_its_bounds_is_named_with_the_axis_and_the_bound(network):
    from stewart_fk_node.guess.network import load_initial_guess
    paper = paper_preset()
    narrow = Geometry(paper.base_points, paper.platform_points, paper.home_lengths,
                      workspace_min=paper.workspace_min,
                      workspace_max=np.r_[paper.workspace_max[:5], 0.2])
    guess = load_initial_guess('', paper)[0] if network else None
    solver = FKSolver(narrow, initial_guess=guess)
    inside, outside = np.array([0.0, 0, 0, 0, 0, 0.195]), np.array([0.0, 0, 0, 0, 0, 0.205])
    assert solver.solve(inverse_kinematics(narrow, inside)).success
    warm = solver.solve(inverse_kinematics(narrow, outside))  # warm, then cold in the budget
    cold = solver.solve(inverse_kinematics(narrow, outside))  # after a failure: cold only
    for result in (warm, cold):
        assert result.status is Status.OUTSIDE_WORKSPACE
        assert 'another assembly mode, or the platform is outside the configured ' \
            'workspace (heave 0.205 m > workspace.max 0.2 m)' in result.message


def test_warm_cycles_reuse_c_and_previous_pose():
    geometry = paper_preset()
    disp, _ = sample('eq23', geometry, np.arange(0.0, 0.2, 0.002))
    solver = FKSolver(geometry, threshold_m=1e-3)
    first = solver.solve(disp[0])
    assert first.cold_start and first.guess == 'centre' and first.factorizations >= 1
    columns = solver.columns
    second = solver.solve(disp[1])
    assert second.success and not second.cold_start and second.guess == 'previous'
    assert second.factorizations == 0 and second.gnrmd_iterations == 0
    # eqs. (21)-(22): P_pre and C carried (bit for bit: no renewal in this cycle)
    np.testing.assert_array_equal(solver.columns, columns)
    assert solver.previous_pose == second.pose


def test_monitor_renews_a_bad_c():
    geometry = paper_preset()
    solver = FKSolver(geometry, threshold_m=1e-2, predictor=False)
    disp, _ = sample('eq23', geometry, np.arange(0.0, 0.1, 0.002))
    solver.solve(disp[0])
    # Spoil the carried C (x 3): its first simplified step overshoots, eq. (18) fails.
    solver.kernel_arrays.cols[:] *= 3.0
    before = np.array(solver.previous_pose)
    result = solver.solve(disp[5])
    assert result.success
    assert result.factorizations == 1
    assert result.gnrmd_iterations == 0
    # C was renewed with J+(P_k) at the pose where the monitor failed: P_pre.
    np.testing.assert_allclose(np.array(solver.columns).T,
                               np.linalg.inv(jacobian(geometry, before)), rtol=1e-12,
                               atol=1e-12)


def test_large_deviation_goes_through_gnrmd():
    geometry = paper_preset()
    solver = FKSolver(geometry, threshold_m=1e-4)
    assert solver.solve(np.full(6, 0.10)).success
    result = solver.solve(np.full(6, 0.105))  # 5 mm > threshold: eq. (22) fails
    assert result.success and result.gnrmd_iterations >= 1 and not result.cold_start


def test_network_guess_hook_is_used_and_refined():
    geometry = paper_preset()
    target = np.array([0.05, -0.02, 0.1, 0.03, -0.04, 0.2])
    calls = []

    def guess(measured):
        calls.append(measured)
        return target + 1e-3  # a rough guess, refined by the solver

    solver = FKSolver(geometry, initial_guess=guess)
    result = solver.solve(inverse_kinematics(geometry, target))
    assert len(calls) == 1 and result.guess == 'network' and result.cold_start
    np.testing.assert_allclose(result.pose, target, atol=1e-8)


def test_failed_network_guess_falls_back_to_the_centre():
    geometry = paper_preset()
    target = np.array([0.0, 0, 0, 0, 0, 0.2])
    mirror = [0.0, 0, 0, 0, 0, 2 * geometry.base_points[0, 2] - 0.2]
    solver = FKSolver(geometry, initial_guess=lambda measured: mirror, max_iterations=20)
    result = solver.solve(inverse_kinematics(geometry, target))
    assert result.success and result.guess == 'centre'
    np.testing.assert_allclose(result.pose, target, atol=1e-8)


@pytest.mark.parametrize('field, value', [
    ('threshold_m', 0.0), ('threshold_m', -1e-3), ('threshold_m', math.nan),
    ('tolerance_m', 0.0), ('max_iterations', 0), ('max_iterations', 2.5),
    ('renew_ratio', 0.0), ('renew_ratio', math.inf), ('c_at_handover', 'yes'),
    ('c_at_handover', 2),
])
def test_runtime_settings_validated(field, value):
    solver = FKSolver(paper_preset())
    with pytest.raises(ValueError, match=field):
        setattr(solver, field, value)


def test_settings_set_later_are_what_a_solver_built_with_them_does():
    geometry = paper_preset()
    disp, _ = _warm_stream(geometry, 40)
    later = FKSolver(geometry)
    values = {'renew_ratio': 1.0, 'c_at_handover': True, 'threshold_m': 2e-4,
              'tolerance_m': 1e-10, 'max_iterations': 40, 'jump_threshold_m': 0.5,
              'branch_guard_ratio': 0.0}
    for name, value in values.items():
        setattr(later, name, value)
        assert getattr(later, name) == getattr(later.settings, name) == value
    built = FKSolver(geometry, **values)
    np.testing.assert_array_equal(later.kernel_arrays.settings, built.kernel_arrays.settings)
    for row in disp:
        a, b = later.solve(row), built.solve(row)
        assert (a.iterations, a.factorizations, a.status) == \
            (b.iterations, b.factorizations, b.status)
        np.testing.assert_allclose(a.pose, b.pose, atol=1e-12)


def test_the_solver_owns_its_settings_and_cold_starts_instead_of_inheriting_them():
    assert FKSolver.__bases__ == (object,)
    solver = FKSolver(paper_preset(), warm_start=False)
    assert isinstance(solver.settings, SolverSettings)
    assert isinstance(solver.cold_starts, ColdStarts)
    assert solver.cold_starts.warm_start is solver.warm_start is False
    with pytest.raises(AttributeError):
        solver.predictor = False  # fixed by the method at construction
    assert FKSolver.threshold_m.__doc__ == SolverSettings.threshold_m.__doc__


def test_constructor_arguments_validated():
    with pytest.raises(ValueError, match='method'):
        FKSolver(paper_preset(), method='bisection')
    with pytest.raises(ValueError, match='start_pose'):
        FKSolver(paper_preset(), start_pose=[0.0] * 5)


@pytest.mark.parametrize('budget', range(1, 11))
def test_a_warm_solve_outside_the_workspace_is_never_converged(budget):
    # Heave 1 cm above the bound: the warm solve converges there, outside the workspace. Some
    # budget is used up exactly by that warm attempt, leaving the cold retry nothing (before
    # the compiled kernel, budget 4 returned that pose as converged).
    geometry = paper_preset()
    inside = geometry.workspace_centre
    outside = inside.copy()
    outside[5] = geometry.workspace_max[5] + 0.01
    solver = FKSolver(geometry)
    assert solver.solve(inverse_kinematics(geometry, inside)).success
    solver.max_iterations = budget
    result = solver.solve(inverse_kinematics(geometry, outside))
    assert result.status in (Status.OUTSIDE_WORKSPACE, Status.MAX_ITERATIONS)
    assert solver.previous_pose is None


def test_an_input_jump_is_solved_from_a_cold_start():
    geometry = paper_preset()
    solver = FKSolver(geometry)  # jump_threshold_m = 0.01
    assert solver.solve(np.full(6, 0.10)).success
    result = solver.solve(np.full(6, 0.13))  # 3 cm in one cycle
    assert result.success and result.cold_start and result.jump == 'input'
    assert result.guess == 'centre'
    np.testing.assert_allclose(inverse_kinematics(geometry, np.array(result.pose)),
                               np.full(6, 0.13), atol=1e-8)
    small = solver.solve(np.full(6, 0.135))  # 5 mm: warm, as eq. (22) says
    assert small.success and not small.cold_start and small.jump == ''
    solver.jump_threshold_m = 0.0  # never
    assert solver.solve(np.full(6, 0.17)).jump == ''


def test_where_a_start_came_from_and_why_are_members_of_their_enums():
    geometry = paper_preset()
    solver = FKSolver(geometry)
    results = [solver.solve(np.full(6, v)) for v in (0.10, 0.13, 0.135, math.nan)]
    results += [solver.solve([0.1] * 6), solver.solve([0.1] * 5)]  # a list: the Python path
    assert [r.guess for r in results] == [StartSource.CENTRE, StartSource.CENTRE,
                                          StartSource.PREVIOUS, StartSource.NONE,
                                          StartSource.CENTRE, StartSource.NONE]
    assert [r.jump for r in results] == [Jump.NONE, Jump.INPUT] + [Jump.NONE] * 4
    assert all(type(r.guess) is StartSource and type(r.jump) is Jump for r in results)
    batch = FKSolver(geometry).solve_batch(np.array([[0.10] * 6, [0.13] * 6, [0.135] * 6]))
    assert batch.guess == (StartSource.CENTRE, StartSource.CENTRE, StartSource.PREVIOUS)
    assert all(type(g) is StartSource for g in batch.guess)


def test_the_branch_guard_solves_a_suspicious_pose_again_cold():
    # A ratio below 1 makes every real motion look like a jump: the guard's re-solve from a
    # cold start must find the very pose the warm solve found.
    geometry = paper_preset()
    disp, _ = sample('eq23', geometry, np.arange(0.0, 0.1, 0.002))
    guarded = FKSolver(geometry, branch_guard_ratio=0.5)
    plain = FKSolver(geometry, branch_guard_ratio=0.0)
    for row in disp[:2]:
        guarded.solve(row)
        plain.solve(row)
    for row in disp[2:]:
        got = guarded.solve(row)
        want = plain.solve(row)
        assert got.success and got.cold_start and got.jump == 'branch'
        assert not want.cold_start and want.jump == ''
        # Both solve F to 1e-8 m, so they agree to about cond(J) x 1e-8.
        np.testing.assert_allclose(got.pose, want.pose, atol=1e-7)


def test_the_branch_guard_rule():
    cols = np.ascontiguousarray(np.eye(6))  # C = I: the input change explains dP = -F0
    previous = np.zeros(6)
    f0 = np.full(6, -1e-3)  # explains dP = +1e-3 on every axis
    explained = np.full(6, 1e-3)
    assert not kernel.branch_jump(explained, previous, cols, f0, 5.0)
    assert not kernel.branch_jump(4.9 * explained, previous, cols, f0, 5.0)
    assert kernel.branch_jump(5.1 * explained + 1e-5, previous, cols, f0, 5.0)
    assert kernel.branch_jump(-3.0 * explained, previous, cols, f0, 1.0)  # the wrong way
    # Standing still: the floor keeps solver noise from counting as a jump.
    assert not kernel.branch_jump(np.full(6, 1e-6), previous, cols, np.zeros(6), 5.0)
    assert kernel.branch_jump(np.full(6, 1e-4), previous, cols, np.zeros(6), 5.0)


def _wide_bounds(geometry: Geometry) -> Geometry:
    """Return the platform with bounds of +-3 rad / +-3 m: only the guards catch a wrong mode."""
    return Geometry(geometry.base_points, geometry.platform_points, geometry.home_lengths,
                    np.array([-3.0, -1.5, -3.0, -3.0, -3.0, -3.0]),
                    np.array([3.0, 1.5, 3.0, 3.0, 3.0, 3.0]))


@pytest.mark.parametrize('far', [False, True], ids=['within', 'beyond'])
def test_another_mode_a_warm_jump_lands_in_is_outside_the_workspace(far):
    # Guards off. A jump between poses of the workspace finds its own mode; a jump to a pose
    # up to 40-52 deg / 0.3-0.5 m beyond it may land in another, and every such one lies
    # outside the workspace, so the bounds keep it off the topic: the solver with the
    # paper's bounds never calls it a success.
    paper = paper_preset()
    wide = _wide_bounds(paper)
    beyond = np.array([0.7, 0.7, 0.9, 0.5, 0.5, 0.3])  # rad, m
    unguarded = {'jump_threshold_m': 0.0, 'branch_guard_ratio': 0.0, 'max_iterations': 30,
                 'start_pose': paper.workspace_centre}
    rng = np.random.default_rng(2026)
    solved = other_modes = 0
    for _ in range(300):
        start = paper.random_poses(1, rng)[0]
        target = (paper.workspace_centre + rng.uniform(-1.0, 1.0, 6) * beyond if far
                  else paper.random_poses(1, rng)[0])
        before, after = inverse_kinematics(wide, start), inverse_kinematics(wide, target)
        solver = FKSolver(wide, **unguarded)
        if not (solver.solve(before).success and (result := solver.solve(after)).success):
            continue
        solved += 1
        if np.allclose(result.pose, target, atol=1e-6):
            continue
        other_modes += 1
        assert not paper.in_workspace(result.pose), (start, target)
        bounded = FKSolver(paper, **unguarded)
        bounded.solve(before)
        kept = bounded.solve(after)
        assert not kept.success or np.allclose(kept.pose, target, atol=1e-6), (start, target)
    assert solved > 250
    if far:
        assert other_modes > 0  # the jumps do reach other modes
    else:
        assert other_modes == 0


@pytest.mark.parametrize('name', ['eq23', 'actuators_1_3', 'all_axes', 'steps'])
def test_no_jump_is_seen_in_smooth_motion_and_every_step_is_one(name):
    geometry = paper_preset()
    disp, _ = sample(name, geometry, np.arange(0.0, 3.0, 0.002))
    solver = FKSolver(geometry)
    jumps = [solver.solve(row).jump for row in disp][1:]
    assert 'branch' not in jumps
    steps = int(np.sum(np.max(np.abs(np.diff(disp, axis=0)), axis=1) > 0.01))
    assert jumps.count('input') == steps
    assert (steps > 0) == (name == 'steps')


@pytest.mark.parametrize('name, value', [('jump_threshold_m', -1.0),
                                         ('branch_guard_ratio', math.nan)])
def test_jump_settings_are_checked(name, value):
    with pytest.raises(ValueError, match=name):
        FKSolver(paper_preset(), **{name: value})


def _warm_stream(geometry, count=60):
    disp, poses = sample('eq23', geometry, np.arange(count) / 500.0)
    return disp, poses


def test_input_order_and_lengths_give_the_same_solutions():
    # The node hands the solver a message's values as they come (any order, lengths or
    # displacements); every cycle must equal the leg-order displacement solve.
    geometry = paper_preset()
    disp, _ = _warm_stream(geometry)
    order = np.array([3, 0, 5, 1, 4, 2])
    plain = FKSolver(geometry)
    mapped = FKSolver(geometry, input_lengths=True)
    mapped.input_order = order
    messages = np.empty_like(disp)
    messages[:, order] = disp + geometry.home_lengths  # message k: leg i at order[i]
    for k in range(len(disp)):
        expected = plain.solve(disp[k])
        got = mapped.solve(messages[k].copy())
        assert got.status is Status.CONVERGED and got.iterations == expected.iterations
        np.testing.assert_allclose(got.pose, expected.pose, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(mapped.input_order, order)


@pytest.mark.parametrize('convert', [
    lambda row: row.tolist(), tuple, lambda row: row.astype(object),
    lambda row: np.asfortranarray(np.repeat(row[:, None], 2, axis=1))[:, 0],
    lambda row: np.frombuffer(row.tobytes()),  # read-only
    lambda row: row.astype('>f8'),  # not the machine's byte order
    lambda row: row.astype(np.float32),
], ids=['list', 'tuple', 'object_array', 'strided', 'read_only', 'big_endian', 'float32'])
def test_any_sequence_of_numbers_is_accepted(convert):
    geometry = paper_preset()
    disp, _ = _warm_stream(geometry, 10)
    reference = FKSolver(geometry)
    solver = FKSolver(geometry)
    for row in disp:
        expected = reference.solve(np.asarray(convert(row), dtype=np.float64))
        got = solver.solve(convert(row))
        assert got.status is Status.CONVERGED
        np.testing.assert_allclose(got.pose, expected.pose, atol=1e-8)


@pytest.mark.parametrize('values, message', [
    (np.full(5, 0.1), 'expected 6 values, got 5'),
    (np.full(7, 0.1), 'expected 6 values, got 7'),
    ([0.1] * 5, 'expected 6 values, got 5'),
    (['a'] * 6, 'expected numbers'),
    (np.array([0.1] * 5 + [np.nan]), 'NaN or infinite'),
    (np.array([0.1] * 5 + [-5.0]), 'L0 + L <= 0'),
])
def test_bad_values_in_a_warm_cycle_are_invalid_input(values, message):
    geometry = paper_preset()
    solver = FKSolver(geometry)
    assert solver.solve(np.full(6, 0.1)).success
    result = solver.solve(values)
    assert result.status is Status.INVALID_INPUT and message in result.message
    assert solver.previous_pose is None  # the next cycle starts cold
    assert solver.solve(np.full(6, 0.1)).success


@pytest.mark.parametrize('order', [[0, 1, 2], [0, 0, 1, 2, 3, 4], [0, 1, 2, 3, 4, 6]])
def test_input_order_must_be_a_permutation(order):
    with pytest.raises(ValueError, match='input_order'):
        FKSolver(paper_preset()).input_order = order


def test_the_warm_result_is_the_keyword_form():
    result = KernelResult(0, 3e-9, 1e-17, 42.0, 1, 2, 1)
    pose = (0.01, 0.02, 0.03, 0.04, 0.05, 0.25)
    assert warm_result(pose, result) == FKResult(
        pose=pose, status=Status.CONVERGED, iterations=3, gnrmd_iterations=1,
        simplified_iterations=2, residual_max_m=3e-9, factorizations=1, cold_start=False,
        guess='previous', condition=42.0, message='', jump='', input_error='')
    assert type(warm_result(pose, result)) is FKResult
    assert warm_result(pose, tuple(result)) == warm_result(pose, result)  # the kernel's tuple
    assert KernelResult._fields == ('code', 'worst', 'total', 'condition', 'gnrmd_iterations',
                                    'simplified_iterations', 'factorizations')


@pytest.mark.parametrize('warm', [True, False], ids=['warm', 'cold'])
def test_a_result_made_in_the_compiled_call_is_an_fkresult_of_python_values(warm):
    geometry = paper_preset()
    disp, _ = _warm_stream(geometry, 3)
    solver = FKSolver(geometry, warm_start=warm)
    for row in disp:
        result = solver.solve(row)
    assert type(result) is FKResult and result.success and result.cold_start is not warm
    assert [type(v) for v in result] == [tuple, Status, int, int, int, float, int, bool,
                                         StartSource, float, str, Jump, str]
    assert all(type(v) is float for v in result.pose)
    assert result == FKResult(**result._asdict())
    assert result.guess == ('previous' if warm else 'centre') and result.message == ''


def test_warm_start_set_after_construction_is_what_the_compiled_call_does():
    geometry = paper_preset()
    disp, _ = _warm_stream(geometry, 3)
    solver = FKSolver(geometry)
    solver.warm_start = False
    assert [solver.solve(row).cold_start for row in disp] == [True] * 3
    assert solver.previous_pose is None
    solver.warm_start = True
    assert [solver.solve(row).cold_start for row in disp] == [True, False, False]
