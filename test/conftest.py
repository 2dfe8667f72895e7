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

"""Shared fixtures: a private ROS_DOMAIN_ID for every test that starts DDS participants."""

import fcntl
import functools
import itertools
import os
import tempfile

import pytest

# Fast DDS maps domains 0..232 to ports; 1..100 stays clear of other users' default 0 and of
# the port ranges of high domain ids.
_DOMAIN_RANGE = range(1, 101)
_TESTS = itertools.count()  # tests of this run that took a domain


def domain_candidates(pid, taken):
    """
    Return the domain ids to try, in order, for this run's ``taken``-th test.

    Each test of a run starts one further along the range: a process a test killed (no DDS
    goodbye) leaves its endpoints in discovery for the participant's lease, and a test that
    reused its domain could find that dead node's service ready and wait for an answer
    that never comes.
    """
    start = (pid + taken) % len(_DOMAIN_RANGE)
    return [_DOMAIN_RANGE[(start + k) % len(_DOMAIN_RANGE)] for k in range(len(_DOMAIN_RANGE))]


@pytest.fixture
def ros_domain_id(monkeypatch):
    """
    Reserve a ROS_DOMAIN_ID no other test or test run on this machine holds, and export it.

    A lock file per domain id (flock, released when the test ends) makes parallel runs, also
    of other checkouts, take different domains; consecutive tests of a run take different
    ones too (:func:`domain_candidates`). The variable is set in os.environ, so rclpy
    contexts created in the test and subprocesses it starts both use it.
    """
    lock_dir = os.path.join(tempfile.gettempdir(), 'stewart_fk_node_domains')
    os.makedirs(lock_dir, exist_ok=True)
    for domain in domain_candidates(os.getpid(), next(_TESTS)):
        handle = open(os.path.join(lock_dir, f'{domain}.lock'), 'w')
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            continue
        monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
        # Discovery stays on this machine.
        monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        try:
            yield domain
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
            handle.close()
        return
    pytest.fail('no free ROS_DOMAIN_ID in 1..100')


@pytest.fixture
def graph(ros_domain_id):
    """Return a :class:`ros_harness.Harness` on the test's own domain, closed afterwards."""
    from ros_harness import Harness
    harness = Harness(ros_domain_id)
    yield harness
    harness.close()


@pytest.fixture
def make_node(graph):
    """
    Return a factory of nodes in the test's graph.

    ``make_node(namespace='', params_file=None, **params)`` adds a StewartFKNode with these
    parameter overrides (dotted names) and returns it (see ``ros_harness.start_node``).
    """
    from ros_harness import start_node
    return functools.partial(start_node, graph)


@pytest.fixture
def running_node(graph, request):
    """
    Return a node running in the test's graph, a driver it has matched, and its poses.

    The node's parameters (dotted names) come from ``@pytest.mark.node_params(**{...})``.
    """
    from ros_harness import run_node
    marker = request.node.get_closest_marker('node_params')
    return run_node(graph, **(marker.kwargs if marker else {}))
