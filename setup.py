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

"""ament_python package stewart_fk_node."""

from glob import glob
import os

from Cython.Build import cythonize
from setuptools import Extension, find_packages, setup
from setuptools.command.build_ext import build_ext

PACKAGE = 'stewart_fk_node'

# The compiled modules: C from Cython when the package is built (pip, make setup, colcon
# build), so that nothing compiles at run time.
COMPILED = ('core._clock', 'core._kernel', 'core._cold_start', 'core._estimates', 'core._batch',
            'core._solve', 'wire._text', 'cycle._outputs', 'cycle._fast_path')
DIRECTIVES = {'language_level': 3, 'boundscheck': False, 'wraparound': False,
              'initializedcheck': False, 'cdivision': True}

# Every executable of the interface: console scripts, installed to lib/<pkg> by setup.cfg so
# that `ros2 run stewart_fk_node <name>` finds them.
EXECUTABLES = {
    'stewart_fk_node': 'stewart_fk_node.ros.node_main:main',
    'stewart_fk_sim': 'stewart_fk_node.ros.sim_main:main',
    'stewart_fk_demo': 'stewart_fk_node.tools.demo_main:main',
    'stewart_fk_replay': 'stewart_fk_node.tools.replay_main:main',
    'stewart_fk_train': 'stewart_fk_node.tools.train_main:main',
    'stewart_fk_bench': 'stewart_fk_node.tools.bench.command:main',
    'stewart_fk_plot': 'stewart_fk_node.tools.plot_main:main',
    'stewart_fk_calibrate': 'stewart_fk_node.tools.calibrate_main:main',
}


class ParallelBuildExt(build_ext):
    """build_ext compiling the extensions side by side (one per CPU) unless told otherwise."""

    def finalize_options(self):
        super().finalize_options()
        if not self.parallel:
            self.parallel = os.cpu_count() or 1


setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={PACKAGE: ['models/*.onnx', 'ros/fastdds_profile.xml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        (os.path.join('share', PACKAGE, 'config'),
         glob('config/*.yaml') + glob('config/*.rviz') + glob('config/*.json')
         + [PACKAGE + '/ros/fastdds_profile.xml']),
        (os.path.join('share', PACKAGE, 'models'), glob(PACKAGE + '/models/*.onnx')),
        (os.path.join('share', PACKAGE, 'launch'), glob('launch/*.launch.py')),
    ],
    ext_modules=cythonize(
        [Extension(f'{PACKAGE}.{name}', [f'{PACKAGE}/{name.replace(".", "/")}.pyx'],
                   extra_compile_args=['-g0'])  # no debug information: a faster build
         for name in COMPILED], compiler_directives=DIRECTIVES, nthreads=os.cpu_count() or 1),
    cmdclass={'build_ext': ParallelBuildExt},
    install_requires=['setuptools'],
    # stewart_fk_replay --scheduler: pip install "stewart_fk_node[cluster]"
    extras_require={'cluster': ['dask[distributed]>=2024.1']},
    zip_safe=False,
    maintainer='stewart_fk_node developers',
    maintainer_email='stewart-fk@example.com',
    description='Real-time forward kinematics of a Stewart platform for ROS 2.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [f'{name} = {target}' for name, target in EXECUTABLES.items()],
    },
)
