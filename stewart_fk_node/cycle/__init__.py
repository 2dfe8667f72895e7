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

"""
The node's compiled cycle: serialized JointState in, every output's CDR bytes out, one call.

Above the pipeline and the diagnostics (whose solver, counts and stats text it serves) and
below the ROS shell and the replay tool, which feed it raw bytes: :mod:`.fast_path` decodes,
solves and hands back one :class:`.fast_path.CycleRun`; :mod:`.replay_batch` runs many messages in
one call for a caller that has them at hand (the replay); :mod:`.outputs` holds the slots
the compiled writers fill.
"""
