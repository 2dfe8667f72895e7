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


"""The shared fixtures' own rules."""

from conftest import domain_candidates


def test_every_domain_is_a_candidate_once_and_the_next_test_starts_elsewhere():
    first, second = domain_candidates(4242, 0), domain_candidates(4242, 1)
    assert sorted(first) == sorted(second) == list(range(1, 101))
    assert first[0] != second[0] and second[0] == first[1]  # not the last test's domain


def test_the_node_factory_is_a_fixture_of_its_own(make_node, graph):
    node = make_node('/robot9', **{'frame_id': 'rig'})
    assert node.get_fully_qualified_name() == '/robot9/stewart_fk_node'
    assert node.get_parameter('frame_id').value == 'rig'
    assert node in graph.nodes
