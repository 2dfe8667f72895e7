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

"""The bench's start-up mode: ready lines, memory, and a system that never gets ready."""

import sys

import pytest
from stewart_fk_node.tools.bench.node_process import Launch, start_once, startup_section
from test_bench_costs import _rows

pytestmark = pytest.mark.slow  # processes that start rclpy and DDS


def test_the_node_and_the_relay_say_they_are_ready_and_their_memory_is_read(ros_domain_id):
    text = startup_section(1, first_rounds=1)
    rows = [line for line in text.splitlines() if line.startswith('| ')][1:]
    assert len(rows) == 4  # node and relay, later and first starts
    for row in rows:
        cells = [cell.strip() for cell in row.strip('|').split('|')]
        ready, worst, memory = float(cells[3]), float(cells[4]), float(cells[6])
        assert 0.0 < ready <= worst < 120.0 and 20.0 < memory < 2000.0, cells
    relay = _rows(text)['bare rclpy relay (serialized, EventsExecutor)']
    assert relay[4] == '1.00x' and relay[6] == '1.00x'


def test_a_process_that_never_says_ready_is_an_error_naming_the_line(ros_domain_id):
    quiet = Launch('quiet', [sys.executable, '-c', 'import time; time.sleep(0.2)'], 'ready!')
    with pytest.raises(RuntimeError, match="no 'ready!' line"):
        start_once(quiet, first=False)
