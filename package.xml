<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>stewart_fk_node</name>
  <version>0.1.0</version>
  <description>
    Real-time forward kinematics of a Stewart platform (deviation-driven solver: neural-network
    initial guess, GNRMD, simplified Newton): JointState in, PoseStamped and diagnostics out.
  </description>
  <maintainer email="stewart-fk@example.com">stewart_fk_node developers</maintainer>
  <license>Apache-2.0</license>

  <!-- The solver's C extensions, built from Cython sources by setup.py (colcon build). -->
  <build_depend>cython3</build_depend>
  <build_depend>python3-dev</build_depend>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- stewart_fk_calibrate (scipy.optimize.least_squares) -->
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <!-- onnxruntime and rosbags have no apt package on Ubuntu 24.04 (pip refuses system
       installs there, PEP 668); the node needs neither (its network is compiled in). The
       replay, training and bag calibration take them from the workspace's venv, as the ROS 2
       documentation does for pip-only packages (README: "ROS route";
       requirements/install_missing.py installs only what the system lacks). onnx is needed
       only by stewart_fk_train to write a model; it says so before training. -->
  <!-- launch/stewart_fk.launch.py -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ament_index_python</exec_depend>

  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>ament_xmllint</test_depend>
  <test_depend>python3-pytest</test_depend>
  <!-- The tests also use mcap, onnx and dask.distributed where installed (pip only, no
       rosdep keys); without them those tests skip and say why. -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
