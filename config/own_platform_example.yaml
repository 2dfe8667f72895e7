# An example of one's own platform: a small hexapod given by its joint points, with absolute
# leg lengths from its driver under its own joint names. Copy it, put in your platform's
# numbers, then check it without DDS:  stewart_fk_node --check-params my_platform.yaml
# Units are SI and radians; frames: base {L} (z up) and platform {U} (REP 103).
/**:  # any namespace: /robot1/stewart_fk_node: would apply to that node alone
  ros__parameters:
    # B_i, the base joints: x1, y1, z1, x2, ... (m, base frame). Six legs here; any n >= 6.
    geometry.base_points: [0.2462, -0.0434, -0.2903, 0.2462, 0.0434, -0.2903,
                           -0.0855, 0.2349, -0.2903, -0.1607, 0.1915, -0.2903,
                           -0.1607, -0.1915, -0.2903, -0.0855, -0.2349, -0.2903]
    # A_i, the platform joints in the platform frame, in the same leg order (m).
    geometry.platform_points: [0.1081, -0.118, 0.0, 0.1081, 0.118, 0.0,
                               0.0481, 0.1526, 0.0, -0.1562, 0.0346, 0.0,
                               -0.1562, -0.0346, 0.0, 0.0481, -0.1526, 0.0]
    # L0_i, the length of each leg at zero actuator displacement (m).
    geometry.home_lengths: [0.33, 0.33, 0.33, 0.33, 0.33, 0.33]
    # The pose bounds: roll, pitch, yaw (rad), x, y, z (m). A solution outside them is
    # another assembly mode and is never published.
    workspace.min: [-0.2, -0.2, -0.3, -0.08, -0.08, -0.05]
    workspace.max: [0.2, 0.2, 0.3, 0.08, 0.08, 0.12]
    # The JointState names of legs 1 ... 6, in leg order (matched by name, never by index).
    joint_names: [actuator_1, actuator_2, actuator_3, actuator_4, actuator_5, actuator_6]
    # The driver reports absolute leg lengths (m); 'displacement' would be L - L0.
    input.length_mode: 'length'
    # Base frame of the published pose.
    frame_id: 'hexapod_base'
    # The bundled network was trained for the paper's platform: train one for this geometry
    # (stewart_fk_train --params-file my_platform.yaml -o my_platform.onnx) and name it here.
    # Until then cold starts begin at the workspace centre (slower, still exact).
    initial_guess.model_path: ''
