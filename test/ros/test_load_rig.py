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

"""The load rig: driver, system under test and listener in their own processes, measured."""

import pytest
from stewart_fk_node.ros.load_rig import measure, OUTPUT_TYPES, REALTIME_PRIORITY
from stewart_fk_node.ros.threads import available_cpus, realtime_refusal

# Seconds each, several processes: `make test-fast` leaves these out.
pytestmark = pytest.mark.slow


@pytest.mark.parametrize('system, pinned, realtime', [
    ('node', False, False), ('relay_raw', True, False), ('node', False, True),
])
def test_the_rig_measures_the_system_under_test(ros_domain_id, system, pinned, realtime):
    refusal = realtime_refusal(REALTIME_PRIORITY) if realtime else ''
    if refusal:
        pytest.skip(f'this OS refuses real-time scheduling here: {refusal}')
    result = measure(system, rate=100.0, seconds=2.0, executor_kind='events', settle=2.0,
                     cpu=available_cpus()[-1] if pinned else None,
                     realtime_priority=REALTIME_PRIORITY if realtime else None)
    assert result['sent'] == 200
    # A smoke test of the rig, not a performance test: latencies in ms from one clock
    # (a unit or clock mix-up gives seconds or years), each process's CPU read.
    assert result['unique'] >= 190, result
    assert 0 < result['p50_ms'] <= result['p99_ms'] <= result['max_ms'] < 1000, result
    assert result['cpu_percent'] > 0 and result['rss_end_mb'] > 10
    assert result['driver_cpu_percent'] > 0 and result['listener_cpu_percent'] > 0
    # memory sampled while the driver ran (after warm-up), as well as at both ends
    assert min(result['rss_start_mb'], result['rss_warm_mb']) > 10, result


def test_a_stalled_node_answers_every_input_queued_meanwhile(ros_domain_id):
    # The whole process stopped for 0.3 s at 500 Hz: 150 inputs wait in the subscription's
    # queue (the default depth holds them; the former default of 100 lost ~50 here).
    result = measure('node', rate=500.0, seconds=2.0, executor_kind='events', settle=2.0,
                     stall=(0.5, 0.3))
    assert result['sent'] == 1000
    assert result['unique'] == 1000, result
    assert result['max_ms'] > 250.0  # the stall happened, and the queued inputs came late


def test_the_listener_subscribes_to_every_output_it_is_asked_for(ros_domain_id):
    result = measure('node', rate=100.0, seconds=2.0, executor_kind='events', settle=2.0,
                     subscribe=tuple(OUTPUT_TYPES))
    assert result['unique'] >= 190, result
    taken = result['extras_taken']
    assert set(taken) == set(OUTPUT_TYPES)
    assert all(count > 0 for count in taken.values()), taken  # the node published each
