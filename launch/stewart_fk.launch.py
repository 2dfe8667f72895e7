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
Start stewart_fk_node, optionally beside the simulated driver.

ros2 launch stewart_fk_node stewart_fk.launch.py params_file:=F namespace:=N
    use_sim_time:=false with_sim:=false trajectory:=all_axes

The shipped parameters files are keyed /** so that they apply under any namespace; the sim
takes the platform from the sections of params_file that apply to the node beside it.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    """Return the node (and the sim with with_sim:=true) with the launch arguments."""
    share = get_package_share_directory('stewart_fk_node')
    params_file = LaunchConfiguration('params_file')
    namespace = LaunchConfiguration('namespace')
    use_sim_time = LaunchConfiguration('use_sim_time')
    common = {'use_sim_time': use_sim_time}
    return LaunchDescription([
        DeclareLaunchArgument(
            'params_file', default_value=os.path.join(share, 'config', 'stewart_fk.yaml'),
            description='parameters file of the node (and the geometry of the sim)'),
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the node and the sim'),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='use /clock (e.g. ros2 bag play --clock)'),
        DeclareLaunchArgument('with_sim', default_value='false',
                              description='also start the simulated driver stewart_fk_sim'),
        DeclareLaunchArgument('trajectory', default_value='all_axes',
                              description="the sim's motion, within the params file's "
                                          'workspace: all_axes moves every axis; eq23 and '
                                          "actuators_1_3 are the paper's, mapped onto it; "
                                          'steps'),
        Node(package='stewart_fk_node', executable='stewart_fk_node', name='stewart_fk_node',
             namespace=namespace, parameters=[params_file, common], output='screen'),
        Node(package='stewart_fk_node', executable='stewart_fk_sim', name='stewart_fk_sim',
             namespace=namespace, output='screen',
             condition=IfCondition(LaunchConfiguration('with_sim')),
             parameters=[{'node_params_file': params_file,
                          'trajectory': LaunchConfiguration('trajectory')}, common]),
    ])
