"""Real-time forward kinematics of a Stewart platform for ROS 2."""
