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

"""The managed node (--lifecycle), driven through its ~/change_state and ~/get_state services."""

from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetState
import numpy as np
from rclpy.parameter import Parameter
from ros_harness import joint_state, pose_vector
from stewart_fk_node.core import inverse_kinematics, paper_preset
from stewart_fk_node.ros.node import StewartFKLifecycleNode

NAMES = [f'leg_{i + 1}' for i in range(6)]
POSE = np.array([0.02, -0.01, 0.03, 0.01, 0.02, 0.22])


def _call(graph, service_type, name, request):
    client = graph.probe.create_client(service_type, f'stewart_fk_node/{name}')
    assert client.wait_for_service(timeout_sec=5.0)
    future = client.call_async(request)
    assert graph.spin_until(future.done)
    graph.probe.destroy_client(client)
    return future.result()


def _state(graph):
    return _call(graph, GetState, 'get_state', GetState.Request()).current_state.id


def _change(graph, transition):
    return _call(graph, ChangeState, 'change_state',
                 ChangeState.Request(transition=Transition(id=transition))).success


def _subscribed(graph):
    return graph.probe.count_subscribers('/joint_states') > 0


def _answers(graph, poses, pub, sec):
    """Publish one input; return whether a pose for it came back."""
    before = len(poses)
    pub.publish(joint_state(NAMES, inverse_kinematics(paper_preset(), POSE), sec=sec))
    return graph.spin_until(lambda: len(poses) > before, timeout=2.0)


def test_the_transitions_configure_activate_deactivate_cleanup_shutdown(graph):
    node = graph.add(StewartFKLifecycleNode(context=graph.context))
    poses = graph.poses()
    pub = graph.publisher()
    assert _state(graph) == State.PRIMARY_STATE_UNCONFIGURED
    assert node.pipeline is None and not _subscribed(graph)
    assert _change(graph, Transition.TRANSITION_CONFIGURE)
    assert _state(graph) == State.PRIMARY_STATE_INACTIVE
    assert node.pipeline is not None
    graph.spin_for(0.3)
    assert not _subscribed(graph)  # inactive: nothing in
    assert _change(graph, Transition.TRANSITION_ACTIVATE)
    assert _state(graph) == State.PRIMARY_STATE_ACTIVE
    graph.wait_for_subscriber(pub)
    assert _answers(graph, poses, pub, 1)
    np.testing.assert_allclose(pose_vector(poses[-1]), POSE, atol=1e-6)
    assert _change(graph, Transition.TRANSITION_DEACTIVATE)
    assert _state(graph) == State.PRIMARY_STATE_INACTIVE
    assert graph.spin_until(lambda: not _subscribed(graph))
    assert not _answers(graph, poses, pub, 2)
    assert _change(graph, Transition.TRANSITION_CLEANUP)
    assert _state(graph) == State.PRIMARY_STATE_UNCONFIGURED and node.pipeline is None
    assert _change(graph, Transition.TRANSITION_CONFIGURE)
    assert _change(graph, Transition.TRANSITION_ACTIVATE)  # a second life works as the first
    graph.wait_for_subscriber(pub)
    assert _answers(graph, poses, pub, 3)
    assert _change(graph, Transition.TRANSITION_ACTIVE_SHUTDOWN)
    assert _state(graph) == State.PRIMARY_STATE_FINALIZED
    assert node.pipeline is None and graph.spin_until(lambda: not _subscribed(graph))


def test_a_bad_configuration_fails_configure_and_stays_unconfigured(graph):
    node = graph.add(StewartFKLifecycleNode(context=graph.context, parameter_overrides=[
        Parameter('joint_names', value=['a', 'b'])]))
    assert not _change(graph, Transition.TRANSITION_CONFIGURE)
    assert _state(graph) == State.PRIMARY_STATE_UNCONFIGURED
    assert node.pipeline is None
