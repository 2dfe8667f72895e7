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

"""The bench's cost tables: the cold-start floor solves what the network's cold start solves."""

import pytest
from stewart_fk_node.core import paper_preset
from stewart_fk_node.tools.bench.costs import cold_floor_section, replay_section, STARTS


def _rows(text):
    lines = [line for line in text.splitlines() if line.startswith('| ')][1:]  # no header
    return {cells[0]: cells[1:] for cells in
            ([cell.strip() for cell in line.strip('|').split('|')] for line in lines)}


@pytest.mark.slow
def test_the_floor_starts_from_the_networks_own_guesses():
    rows = _rows(cold_floor_section(paper_preset(), 60, 5, 2, 1e-8))
    network, free, centre = (rows[name] for name in STARTS)
    # median, p99, x centre, iterations, factorizations, failures
    assert network[3:] == free[3:]  # the same iterations from the same guesses
    assert network[5] == centre[5] == '0'
    assert float(centre[3]) > 1.5 * float(network[3])  # the guess saves steps
    assert centre[2] == '1.00x'
    assert all(float(row[0]) > 0 and float(row[1]) >= float(row[0]) for row in rows.values())


@pytest.mark.slow
def test_the_replay_table_holds_the_replay_and_the_fleet_to_the_copy_floor():
    rows = _rows(replay_section(1.0, rounds=1))
    assert list(rows) == ['copy floor (read + 3 raw writes)', 'replay',
                          'fleet of 4 bags, 1 local worker', 'fleet of 4 bags, 2 local workers']
    assert rows['copy floor (read + 3 raw writes)'][2] == '1.00x'
    # us per message, messages/s, x copy floor: each positive, the two rates consistent
    for us, rate, ratio in rows.values():
        assert float(us) > 0 and float(ratio.rstrip('x')) > 0
        assert abs(float(rate) - 1e6 / float(us)) <= 0.01 * float(rate) + 1
