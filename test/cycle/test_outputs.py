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

"""The compiled outputs' slots against the general way's writers."""

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
from rclpy.serialization import deserialize_message, serialize_message
from ros_harness import joint_state
from stewart_fk_node.core import Status
from stewart_fk_node.core.transforms import rpy_to_quaternion
from stewart_fk_node.cycle.fast_path import RUN_WRITTEN, SerializedCycle
from stewart_fk_node.cycle.outputs import OutputPlan, STATS_MESSAGE
from stewart_fk_node.pipeline import FKPipeline
from stewart_fk_node.pipeline.diagnostics import LEVEL_OK, STATS_KEYS
from stewart_fk_node.wire import cdr
from stewart_fk_node.wire.text import general_text

NAMES = [f'leg_{i + 1}' for i in range(6)]


def _warm_cycle(**wanted):
    """Return (pipeline, plan, the raw input) after a converged compiled cycle."""
    pipeline = FKPipeline({})
    reader = cdr.JointStateReader()
    plan = OutputPlan.of('base', 'platform', pipeline.estimates.variances_m2,
                         'node: solver_stats', 'hw')
    for name, want in wanted.items():
        plan.want(name, want)
    serialized = SerializedCycle(pipeline, reader, plan)
    sec, nanosec, names, positions, _ = reader.read(
        serialize_message(joint_state(NAMES, np.full(6, 0.17))))
    assert pipeline.process(names, positions, 0).success
    serialized.arm()
    raw = serialize_message(joint_state(NAMES, np.full(6, 0.1701), sec=5, nanosec=7))
    assert serialized.run(raw) is RUN_WRITTEN
    return pipeline, plan, raw


def test_tf_slot_is_the_tf_message_of_the_pose():
    pipeline, plan, _ = _warm_cycle(tf=True)
    written = plan.written()
    assert sorted(written) == ['pose', 'tf']
    pose = pipeline.solver.previous_pose
    expected = cdr.tf_message(5, 7, 'base', 'platform',
                              (*pose[3:], *rpy_to_quaternion(*pose[:3])))
    assert written['tf'][:-56] == expected[:-56]
    np.testing.assert_allclose(np.frombuffer(written['tf'][-56:]),
                               np.frombuffer(expected[-56:]), rtol=0, atol=1e-15)


def test_stats_slot_is_the_general_ways_diagnostic_array():
    pipeline, plan, _ = _warm_cycle(stats=True)
    written = plan.written()['stats']
    msg = deserialize_message(written, DiagnosticArray)
    status = msg.status[0]
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (5, 7)
    assert status.level == LEVEL_OK and status.message == Status.CONVERGED.value == STATS_MESSAGE
    assert (status.name, status.hardware_id) == ('node: solver_stats', 'hw')
    assert [kv.key for kv in status.values] == list(STATS_KEYS)
    values = {kv.key: kv.value for kv in status.values}
    assert values['cold_start'] == 'False' and values['guess'] == 'previous'
    assert values['jump'] == '' and values['threshold_m'] == general_text(1e-4, 6) == '0.0001'
    assert int(values['iterations']) == (int(values['gnrmd_iterations'])
                                         + int(values['simplified_iterations']))
    assert 0.0 < float(values['solve_time_us']) < 1e5
    assert float(values['residual_max_m']) < 1e-8


def test_nothing_unwanted_is_written_and_a_slot_without_template_is_never_wanted():
    _, plan, _ = _warm_cycle()
    assert list(plan.written()) == ['pose']
    plan.want('markers', True)  # no markers template in this plan
    assert not plan.wanted('markers')


def test_no_estimate_is_written_at_a_singular_pose():
    # The platform in the base plane: every leg horizontal, J singular. The compiled cycle
    # writes no covariance and no twist from rates; the general way publishes none either.
    from stewart_fk_node.core import estimates, kernel, paper_preset
    from stewart_fk_node.cycle import outputs
    geometry = paper_preset()
    plan = OutputPlan.of('base', 'platform', np.full(6, 1e-10))
    plan.want('cov', True)
    plan.want('twist', True)
    legs = kernel.leg_table(geometry.platform_points, geometry.base_points,
                            geometry.home_lengths)
    flat = np.array([0.0, 0.0, 0.0, 0.0, 0.0, geometry.base_points[0, 2]])
    plan.per_leg[0] = 0.01  # leg rates
    track, stamps = estimates.track_arrays()
    empty = np.zeros((6, 6))
    outputs.write_estimates(plan.buffer, plan.slots, 1, 2, legs, flat, empty, empty,
                            np.zeros((6, 12)), False, outputs.RATES_VALID, plan.per_leg,
                            estimates.estimate_array(6), track, stamps, plan.numbers)
    assert plan.written() == {}


def test_the_general_way_publishes_no_estimate_at_a_singular_pose(graph, make_node):
    from stewart_fk_node.core import paper_preset
    from stewart_fk_node.core.results import warm_result
    from stewart_fk_node.pipeline import Cycle
    node = make_node()
    published = []
    outputs = node.outputs
    outputs.cov.publish = outputs.twist.publish = published.append
    outputs.pose.publish = lambda data: None
    outputs.plan.want('cov', True)  # as while subscribed
    outputs.plan.want('twist', True)
    flat = (0.0, 0.0, 0.0, 0.0, 0.0, float(paper_preset().base_points[0, 2]))
    cycle = Cycle(warm_result(flat, (0, 0.0, 0.0, 1.0, 1, 0, 1)), '', '', 0.0)
    outputs.publish_cycle(1_000_000_002, cycle, [0.01] * 6)
    assert published == []
    # Where J is regular the covariance goes out (the twist wants matched names or a track).
    regular = (0.0, 0.0, 0.0, 0.0, 0.0, 0.2)
    outputs.publish_cycle(1_000_000_002, Cycle(warm_result(regular, (0, 0.0, 0.0, 1.0, 1, 0,
                                                                     1)), '', '', 0.0),
                          [0.01] * 6)
    assert len(published) == 1
