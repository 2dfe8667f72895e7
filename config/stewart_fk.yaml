# stewart_fk_node parameters, every one at its default.
# Generated from stewart_fk_node/params.py (the one table); units are SI.
# Use: ros2 run stewart_fk_node stewart_fk_node --ros-args --params-file F
#      stewart_fk_replay IN_BAG OUT_BAG --params-file F
# Keyed /** so that it applies under any namespace; /robot1/stewart_fk_node:
# would apply to that node alone.
/**:
  ros__parameters:
    # explicit base joints B_i as x1, y1, z1, x2, ... (m, base frame); empty = the symmetric layout (double[], read-only)
    # geometry.base_points: [x1, y1, z1, x2, ...]  (unset: [])
    # explicit platform joints A_i as x1, y1, z1, ... (m, platform frame) (double[], read-only)
    # geometry.platform_points: [x1, y1, z1, x2, ...]  (unset: [])
    # explicit home lengths L0_i (m): leg lengths at zero displacement (double[], read-only)
    # geometry.home_lengths: [L0_1, L0_2, ...]  (unset: [])
    # symmetric layout: base joint circle radius R (m) (double, read-only, range [0.001, 100])
    geometry.base_radius: 0.794
    # symmetric layout: platform joint circle radius r (m) (double, read-only, range [0.001, 100])
    geometry.platform_radius: 0.58
    # symmetric layout: angle between the two base joints of a pair (rad) (double, read-only, range [1e-06, 2])
    geometry.base_pair_angle: 0.2617993877991494
    # symmetric layout: angle between the two platform joints of a pair (rad) (double, read-only, range [1e-06, 2])
    geometry.platform_pair_angle: 0.3490658503988659
    # symmetric layout: home length L0 of every leg (m) (double, read-only, range [0.001, 100])
    geometry.home_length: 0.719
    # lower pose bounds roll, pitch, yaw (rad), x, y, z (m); a solution outside the bounds is another assembly mode and is not published (double[], read-only)
    workspace.min: [-0.3508111796508603, -0.3508111796508603, -0.3508111796508603, -0.236, -0.236, 0.0]
    # upper pose bounds roll, pitch, yaw (rad), x, y, z (m) (double[], read-only)
    workspace.max: [0.3508111796508603, 0.3508111796508603, 0.3508111796508603, 0.236, 0.236, 0.39]
    # JointState name of leg i, in leg order (default leg_1 ... leg_n); legs are matched by name, never by index (string[], read-only)
    joint_names: ['leg_1', 'leg_2', 'leg_3', 'leg_4', 'leg_5', 'leg_6']
    # 'displacement': JointState.position is L_i (m, the paper's eq. 3); 'length': the absolute leg length (m) (string, read-only)
    input.length_mode: 'displacement'
    # ignore JointState names that are not legs (an aggregate joint_states, e.g. joint_state_broadcaster's); every leg must still be present (bool, read-only)
    input.ignore_unknown_joints: false
    # actuator measurement noise (m), one value for every leg or one per leg: the covariance of platform_pose_cov (double[], read-only)
    input.length_stddev: [1.0e-05]
    # the stamp of the outputs: 'header', the JointState's; 'receipt', the node's clock when it arrives (use_sim_time honoured); 'auto', the header's when not zero, else the receipt time (string, read-only)
    input.stamp: 'auto'
    # a header stamp further than this (s) from the node's clock is reported once (WARN: a driver on another clock); 0 = never (double, read-only, range [0, 1e+09])
    input.max_stamp_age: 1.0
    # depth of the joint_states subscription queue: inputs that arrive while the node is busy wait here, and are lost only beyond this many (int, read-only, range [1, 10000])
    input.queue_depth: 1000
    # epsilon_max (m): GNRMD until max abs(F_i) < this, then simplified Newton (eq. 15); also the deviation test of eq. (22) (double, settable at run time, range [1e-12, 1])
    solver.threshold: 0.0001
    # epsilon_min (m): converged when max abs(F_i) < this (eq. 19) (double, settable at run time, range [1e-15, 0.01])
    solver.tolerance: 1.0e-08
    # N: at most this many iterations per cycle (eq. 20) (int, settable at run time, range [1, 1000])
    solver.max_iterations: 10
    # an input change above this in one cycle (m, max over the legs) is a jump: solved from a cold start (network guess) instead of the previous pose; 0 = never (double, settable at run time, range [0, 10])
    solver.jump_threshold: 0.01
    # branch guard: a warm solution that moved more than this times the change the input explains (|P - P_pre| > ratio |J+ dL| + 1e-5) is another assembly mode and is solved again from a cold start; 0 = off (double, settable at run time, range [0, 1e+06])
    solver.branch_guard_ratio: 5.0
    # adapt the threshold online to the fastest value (1e-6 ... 1e-2 m); the value in force is in the diagnostics (threshold_m) (bool, settable at run time)
    solver.auto_threshold: false
    # ONNX initial-guess model; '' = the bundled model when it fits the geometry (string, read-only)
    initial_guess.model_path: ''
    # header.frame_id of the published pose (the base frame {L}) (string, read-only)
    frame_id: 'stewart_base'
    # child frame of the /tf transform frame_id -> platform (the platform frame {U}) (string, read-only)
    platform_frame_id: 'stewart_platform'
    # publish /tf (tf2_msgs/TFMessage) frame_id -> platform_frame_id per pose, where tf2_msgs is installed (bool, read-only)
    tf.publish: true
    # period of the /diagnostics status (s) (double, settable at run time, range [0.05, 3600])
    diagnostics.period: 1.0
    # no input for this long (s) makes the status STALE (double, settable at run time, range [0.01, 3600])
    diagnostics.stale_timeout: 1.0
    # WARN when the condition number of the Jacobian exceeds this (a singularity is near) (double, settable at run time, range [1, 1e+12])
    diagnostics.condition_warn: 100.0
    # hardware_id of the diagnostic status; '' = NAMESPACE/stewart_platform (stewart_platform at the root namespace) (string, read-only)
    diagnostics.hardware_id: ''
    # CPUs to bind every thread of the node's process to at start, as ros2_control's cpu_affinity; empty = where the OS schedules them (docs/realtime.md) (int[], read-only)
    # cpu_affinity: [1]  (unset: [])
    # SCHED_FIFO priority of every thread of the node's process, as ros2_control's thread_priority; 0 = normal scheduling. Needs an rtprio limit or CAP_SYS_NICE (docs/realtime.md) (int, read-only, range [0, 99])
    realtime_priority: 0
