"""The shared spin loop: it delivers messages, ends on its future, its time and shutdown."""

import time

import pytest
import rclpy
from rclpy.task import Future
from sensor_msgs.msg import JointState
from stewart_fk_node.ros_main import EXECUTORS, make_executor, spin_until


@pytest.fixture
def context(ros_domain_id):
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain_id)
    yield context
    rclpy.try_shutdown(context=context)


@pytest.mark.parametrize('kind', EXECUTORS)
def test_spin_until_delivers_and_ends_on_its_future(context, kind):
    executor = make_executor(kind, context)
    node = rclpy.create_node('spin_probe', context=context)
    executor.add_node(node)
    got = []
    done = Future()

    def on_message(msg):
        got.append(msg)
        if len(got) == 5:
            done.set_result(True)

    node.create_subscription(JointState, 'spin_probe', on_message, 10)
    pub = node.create_publisher(JointState, 'spin_probe', 10)
    timer = node.create_timer(0.02, lambda: pub.publish(JointState()))
    start = time.monotonic()
    spin_until(executor, done, seconds=20.0)
    assert done.done() and len(got) == 5
    assert time.monotonic() - start < 10.0
    node.destroy_timer(timer)
    # Without a future: it returns once its time is up.
    start = time.monotonic()
    spin_until(executor, seconds=0.3)
    assert 0.25 < time.monotonic() - start < 3.0
    executor.shutdown()
    node.destroy_node()


def test_spin_until_returns_on_shutdown(context):
    executor = make_executor('events', context)
    node = rclpy.create_node('spin_probe', context=context)
    executor.add_node(node)
    node.create_timer(0.2, lambda: context.try_shutdown())
    start = time.monotonic()
    spin_until(executor, seconds=20.0)
    assert time.monotonic() - start < 5.0
    executor.shutdown()
    node.destroy_node()
