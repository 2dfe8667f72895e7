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

"""stewart_fk_calibrate: a platform built off its drawing, fitted from a tracker recording."""

import json

from geometries import irregular
import numpy as np
import pytest
from stewart_fk_node.core import inverse_kinematics, paper_preset
from stewart_fk_node.core.geometry import perturbed
from stewart_fk_node.params.file import load_params_file
from stewart_fk_node.params.table import defaults, geometry_from_params
from stewart_fk_node.ros.check import check_params_file
from stewart_fk_node.tools.bag_io import write_tracker_bag
from stewart_fk_node.tools.calibrate_main import main
from stewart_fk_node.tools.calibration_data import pair
from stewart_fk_node.tools.calibration_fit import CalibrationModel, fit

NOMINAL = "/**:\n  ros__parameters:\n    solver.threshold: 5e-5\n    frame_id: 'rig'\n"
NOISE_M, NOISE_RAD = 2e-5, np.radians(0.002)


def _calibrate(tmp_path, *extra, nominal=NOMINAL):
    (tmp_path / 'nominal.yaml').write_text(nominal)
    argv = [str(tmp_path / 'in'), '--truth-topic', '/tracker_pose', '--params-file',
            str(tmp_path / 'nominal.yaml'), '-o', str(tmp_path / 'cal.yaml'), '--report',
            str(tmp_path / 'report.json'), *extra]
    return main(argv)


def _uniform(geometry, error_m, seed):
    """Every joint coordinate and home length off by up to ``error_m``."""
    from stewart_fk_node.core import Geometry
    rng = np.random.default_rng(seed)
    return Geometry(geometry.base_points + rng.uniform(-error_m, error_m, (geometry.n_legs, 3)),
                    geometry.platform_points
                    + rng.uniform(-error_m, error_m, (geometry.n_legs, 3)),
                    geometry.home_lengths + rng.uniform(-error_m, error_m, geometry.n_legs),
                    geometry.workspace_min, geometry.workspace_max)


@pytest.mark.slow
def test_a_platform_off_by_a_millimetre_is_calibrated_to_the_trackers_noise(tmp_path, capsys):
    true = _uniform(paper_preset(), 1e-3, seed=7)
    write_tracker_bag(tmp_path / 'in', true, seconds=8.0, tracker_rate=100.0,
                      position_noise_m=NOISE_M, angle_noise_rad=NOISE_RAD, seed=3)
    assert _calibrate(tmp_path, '--plot', str(tmp_path / 'errors.png')) == 0
    report = json.loads((tmp_path / 'report.json').read_text())
    assert report['pairs'] == 800 and report['held_out'] == 160
    assert report['pairs_dropped'] == 0
    assert report['unidentifiable'] == [] and report['condition_number'] < 1e4
    before, after = report['before'], report['after']
    assert before['rms_position_m'] > 1e-3  # millimetres off with the drawing
    noise_3d = NOISE_M * np.sqrt(3)
    assert after['rms_position_m'] < 3 * noise_3d
    assert after['rms_position_m'] * 10 < before['rms_position_m']
    assert after['rms_angle_rad'] * 10 < before['rms_angle_rad']
    truth = np.concatenate([true.base_points.ravel(), true.platform_points.ravel(),
                            true.home_lengths])
    z = [abs(p['fitted'] - t) / p['standard_error']
         for p, t in zip(report['parameters'], truth)]
    assert len(z) == 42 and np.median(z) < 1.5 and max(z) < 5.0  # within their errors
    assert (tmp_path / 'errors.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    out = capsys.readouterr().out
    assert 'stewart_fk_train --params-file' in out and 'fingerprint' in out
    # The calibrated file: the nominal one's other parameters kept, read as rcl reads them;
    # --check-params takes it and it is the fitted geometry.
    given = load_params_file(str(tmp_path / 'cal.yaml'))
    assert given['solver.threshold'] == 5e-5 and given['frame_id'] == 'rig'
    check_params_file(str(tmp_path / 'cal.yaml'))
    values = defaults()
    values.update(given)
    fitted = geometry_from_params(values)
    np.testing.assert_allclose(fitted.base_points, true.base_points, atol=5e-4)
    assert fitted.fingerprint() != paper_preset().fingerprint()


@pytest.mark.slow
def test_an_eight_leg_irregular_platform_with_its_frames(tmp_path):
    nominal = irregular(5, legs=8)
    true = perturbed(nominal, 5e-4, seed=2)
    write_tracker_bag(tmp_path / 'in', true, seconds=6.0, names=[f'j{i}' for i in range(8)],
                      position_noise_m=NOISE_M, angle_noise_rad=NOISE_RAD)
    text = (NOMINAL + f'    geometry.base_points: {nominal.base_points.ravel().tolist()}\n'
            f'    geometry.platform_points: {nominal.platform_points.ravel().tolist()}\n'
            f'    geometry.home_lengths: {nominal.home_lengths.tolist()}\n'
            f'    workspace.min: {nominal.workspace_min.tolist()}\n'
            f'    workspace.max: {nominal.workspace_max.tolist()}\n'
            f"    joint_names: {[f'j{i}' for i in range(8)]}\n")
    for frames in ((), ('--fit-frames',)):
        assert _calibrate(tmp_path, '--force', *frames, nominal=text) == 0
        report = json.loads((tmp_path / 'report.json').read_text())
        assert len(report['parameters']) == 8 * 7 + (12 if frames else 0)
        # Eight legs off their drawing: no pose of the nominal geometry has those lengths.
        assert report['before']['unsolved'] == report['held_out']
        assert report['after']['unsolved'] == 0
        assert report['after']['rms_position_m'] < 3 * NOISE_M * np.sqrt(3)


def test_a_tracker_in_its_own_frame_is_fitted_with_the_gauge_fixed():
    # The measured pose is the marker in the tracker's frame: both frames are fitted, and the
    # points keep the nominal frames' definition (no net shift or turn of either set).
    geometry = paper_preset()
    rng = np.random.default_rng(4)
    poses = geometry.random_poses(400, rng) * 0.6 + 0.4 * geometry.workspace_centre
    model = CalibrationModel(geometry, fit_frames=True)
    truth = np.zeros(model.size)
    truth[-12:] = [0.01, -0.02, 0.03, 0.05, -0.04, 0.02, -0.01, 0.02, 0.01, 0.003, 0.002, -0.01]
    r, q = model.platform_poses(truth, poses)  # the platform, from what the tracker saw
    from stewart_fk_node.core.transforms import quaternion_to_rpy
    from scipy.spatial.transform import Rotation
    rpy = np.array([quaternion_to_rpy(*quat) for quat in Rotation.from_matrix(r).as_quat()])
    values = inverse_kinematics(geometry, np.concatenate([rpy, q], axis=1))
    result = fit(model, poses, values)
    assert result.unidentifiable == [] and result.rms_residual_m < 1e-9
    np.testing.assert_allclose(result.params[-12:], truth[-12:], atol=1e-7)
    np.testing.assert_allclose(result.corrections[:36], 0.0, atol=1e-7)


def test_a_heave_only_motion_names_what_it_cannot_tell_apart():
    heave = np.zeros((300, 6))
    heave[:, 5] = np.linspace(0.1, 0.3, 300)
    model = CalibrationModel(paper_preset())
    result = fit(model, heave, inverse_kinematics(paper_preset(), heave))
    # Without rotations only each leg's B_i - A_i (and its length) is seen: 4 per leg lost.
    assert len(result.unidentifiable) == 24
    assert all('point_' in combination for combination in result.unidentifiable)


def test_pairs_across_a_gap_or_outside_the_legs_are_dropped_and_counted():
    joint_stamps = np.array([0, 2, 4, 6, 20, 22, 24], dtype=np.int64) * 1_000_000
    values = np.arange(7, dtype=float)[:, None] * np.ones((1, 6))
    truth_stamps = np.array([-1, 1, 3, 5, 13, 21, 23, 30], dtype=np.int64) * 1_000_000
    got = pair(joint_stamps, values, truth_stamps, np.zeros((8, 6)))
    assert got.dropped == {'outside': 2, 'gap': 1}
    np.testing.assert_allclose(got.values[:, 0], [0.5, 1.5, 2.5, 4.5, 5.5])


@pytest.mark.parametrize('case, message', [
    ('no_topic', 'has no topic /nope'),
    ('wrong_type', '/joint_states is sensor_msgs/msg/JointState, not a measured pose'),
    ('names', 'do not match joint_names'),
    ('too_few', 'too few pairs'),
    ('heave', 'does not excite the geometry'),
    ('steps', 'too few distinct poses'),  # five poses, however long it stands at each
    ('no_bag', 'cannot read bag'),
    ('non_finite', 'non-finite values'),
])
def test_a_recording_that_cannot_serve_is_one_line_and_nothing_written(tmp_path, capsys, case,
                                                                       message):
    from stewart_fk_node.tools import bag_io
    true = perturbed(paper_preset(), 5e-4)
    seconds = 0.1 if case == 'too_few' else 2.0
    noise = np.nan if case == 'non_finite' else NOISE_M
    if case != 'no_bag':
        bag_io.write_tracker_bag(
            tmp_path / 'in', true, seconds=seconds, position_noise_m=noise,
            trajectory={'heave': heave_only, 'steps': 'steps'}.get(case, 'all_axes'),
            names=['a'] * 6 if case == 'names' else bag_io.DEFAULT_NAMES)
    topic = {'no_topic': '/nope', 'wrong_type': '/joint_states'}.get(case, '/tracker_pose')
    (tmp_path / 'nominal.yaml').write_text(NOMINAL)
    code = main([str(tmp_path / 'in'), '--truth-topic', topic, '--params-file',
                 str(tmp_path / 'nominal.yaml'), '-o', str(tmp_path / 'cal.yaml'), '--report',
                 str(tmp_path / 'report.json')])
    err = capsys.readouterr().err
    assert code == 2 and message in err, err
    assert err.startswith('stewart_fk_calibrate: error: ') and len(err.strip().splitlines()) == 1
    assert not (tmp_path / 'cal.yaml').exists() and not (tmp_path / 'report.json').exists()


def heave_only(geometry, times):
    """Return the legs and poses of a platform that only heaves (the poses differ in z)."""
    poses = np.zeros(np.shape(times) + (6,))
    poses[..., 5] = geometry.workspace_centre[5] + 0.1 * np.sin(np.asarray(times))
    return inverse_kinematics(geometry, poses), poses


def test_the_fit_holds_out_every_fifth_pair_and_checks_the_fit_on_them(tmp_path):
    # The tool's fit_recording, which the bench's rows call too.
    from stewart_fk_node.tools.calibrate_main import fit_recording
    from stewart_fk_node.tools.calibration_data import CalibrationError, read_recording
    from stewart_fk_node.tools.bag_io import DEFAULT_NAMES
    nominal = paper_preset()
    write_tracker_bag(tmp_path / 'in', perturbed(nominal, 5e-4, seed=4), seconds=6.0,
                      position_noise_m=NOISE_M, angle_noise_rad=NOISE_RAD, seed=5)
    data = pair(*read_recording(str(tmp_path / 'in'), '/tracker_pose', '/joint_states',
                                DEFAULT_NAMES))
    done = fit_recording(data, CalibrationModel(nominal))
    count = len(data.stamps_ns)
    assert done.held_out == count // 5 and count > 500
    assert done.fit_s > 0.0 and done.result.status[0] != 0
    before, after = done.errors['before'], done.errors['after']  # (position m, angle rad)
    assert before.shape == after.shape == (done.held_out, 2)
    rms = np.sqrt(np.mean(after[:, 0] ** 2))
    assert rms < 3 * NOISE_M * np.sqrt(3.0) and rms < np.sqrt(np.mean(before[:, 0] ** 2)) / 10
    with pytest.raises(CalibrationError, match='too few pairs'):
        fit_recording(data, CalibrationModel(nominal), hold_out=count + 1)


@pytest.mark.slow
def test_the_bench_row_calibrates_an_unseen_platform_and_refuses_steps():
    from stewart_fk_node.tools.bench.calibration import calibration_section
    text = calibration_section(quick=True)
    rows = [line for line in text.splitlines() if line.startswith('| paper') or
            line.startswith('| irregular')]
    assert len(rows) == 3
    assert 'better' in rows[0] and 'refused' in rows[1] and 'better' in rows[2]


@pytest.mark.slow
def test_a_recording_of_the_simulated_driver_calibrates_its_platform(graph, tmp_path):
    # As `ros2 bag record /joint_states /tracker_pose` beside the sim would record them.
    from rclpy.parameter import Parameter
    from rosbags.rosbag2 import Writer
    from sensor_msgs.msg import JointState
    from geometry_msgs.msg import PoseStamped
    from stewart_fk_node.ros.sim import SimNode
    from stewart_fk_node.tools.bag_io import typestore
    from stewart_fk_node.wire.cdr import stamp
    sim = graph.add(SimNode(context=graph.context, parameter_overrides=[
        Parameter('trajectory', value='all_axes'), Parameter('true_geometry_error_m', value=5e-4),
        Parameter('true_geometry_seed', value=3), Parameter('tracker.rate', value=100.0)]))
    writer = Writer(str(tmp_path / 'in'), version=9)
    writer.open()
    counts = {}
    for msg_type, topic in ((JointState, '/joint_states'), (PoseStamped, '/tracker_pose')):
        typename = f'{msg_type.__module__.split(".")[0]}/msg/{msg_type.__name__}'
        connection = writer.add_connection(topic, typename, typestore=typestore())
        counts[topic] = 0

        def record(raw, connection=connection, topic=topic):
            sec, nanosec = stamp(raw)
            writer.write(connection, sec * 10**9 + nanosec, raw)
            counts[topic] += 1

        graph.probe.create_subscription(msg_type, topic, record, 1000, raw=True)
    assert graph.spin_until(lambda: counts['/tracker_pose'] >= 800, timeout=60.0), counts
    writer.close()
    assert sim.true_geometry.fingerprint() != sim.geometry.fingerprint()
    assert _calibrate(tmp_path) == 0
    report = json.loads((tmp_path / 'report.json').read_text())
    assert report['pairs'] >= 700
    assert report['after']['rms_position_m'] < 3 * 2e-5 * np.sqrt(3)
    assert report['after']['rms_position_m'] * 10 < report['before']['rms_position_m']
