# nudge trial configuration: the built-in defaults, written out (docs/trials.md).
# Every section and key is optional; unknown sections or keys are errors.
# Run: nudge trial --condition S+VV --subject-seed 3 --out out/ --config configs/default.yaml

control:                      # the control core (docs/configuration.md), a few of its keys
  dt_s: 0.001
  velocity_scale: 0.5
  max_tool_speed_m_s: 0.25
  max_tool_rate_rad_s: 1.0
  stop_time_s: 0.003          # emergency ramp to rest on a lost link or stale master
  joint_limit_cost: {k_h: 20.0, q_threshold_rad: 0.35}
  approach: {k_gain: 1.0, d_min_m: 0.02, hold_distance_m: 0.10}
  coupling:
    shared_pv: {k_lambda: [2.0, 1.5, 2.0, 2.0], k_spring: [100, 100, 100, 1, 1, 1], b_damping: [8, 8, 8, 0.05, 0.05, 0.05]}
    shared_vv: {k_lambda: [1.0, 1.0, 1.0, 1.0], b_damping: [5, 5, 5, 0.03, 0.03, 0.03]}
    teleop_pv: {k_lambda: [2.0, 2.0, 2.0, 1.5, 1.5, 1.5], k_spring: [100, 100, 100, 1, 1, 1], b_damping: [8, 8, 8, 0.05, 0.05, 0.05]}
    teleop_vv: {k_lambda: [1, 1, 1, 1, 1, 1], b_damping: [5, 5, 5, 0.03, 0.03, 0.03]}

scene:
  object: {size_m: [0.21, 0.09, 0.03], mass_kg: 0.28, friction: 0.5, x_m: 0.55, y_m: 0.10, yaw_deg: 30.0}
  gripper: {tcp_offset_m: 0.17, max_opening_m: 0.12, min_opening_m: 0.0, close_time_s: 0.25, open_time_s: 0.25,
            finger_length_m: 0.06, finger_width_m: 0.02, finger_thickness_m: 0.01, grip_force_N: 40.0}
  grasp: {max_axis_angle_deg: 15.0, max_finger_angle_deg: 15.0, max_offset_long_m: 0.05, min_finger_overlap_m: 0.008}
  sensor: {rate_hz: 30.0, bias_position_m: 0.0, bias_angle_deg: 0.0, noise_position_m: 0.0, noise_angle_deg: 0.0}
  q_home_deg: [-11.459, -90.527, 200.535, 0.0, 58.442, 0.0]
  lift_height_m: 0.05
  brake_decel_scale: 10.0     # kinematic slave: braking margin of the drives (emergency stops)

master:                       # simulated Virtuose 6D (eq. 6)
  mass: [1.0, 1.0, 1.0, 0.01, 0.01, 0.01]
  viscous: [2.0, 2.0, 2.0, 0.02, 0.02, 0.02]
  workspace_radius_m: 0.9
  rotation_limit_rad: 1.2

operator:                     # population of virtual subjects: [mean, sd, min, max] (docs/operator_model.md)
  visuomotor_delay_s: [0.20, 0.025, 0.15, 0.25]
  reaction_time_s: [0.35, 0.08, 0.20, 0.60]
  fitts_a_s: [0.20, 0.04, 0.10, 0.30]
  fitts_b_s: [0.15, 0.03, 0.08, 0.25]
  refractory_s: [0.20, 0.03, 0.15, 0.30]
  motor_noise: [0.08, 0.02, 0.03, 0.15]
  timing_cv: [0.10, 0.03, 0.04, 0.20]
  percept_position_m: [0.003, 0.001, 0.001, 0.006]
  percept_weber: [0.03, 0.01, 0.01, 0.06]
  percept_depth_factor: [2.0, 0.3, 1.2, 3.0]
  percept_angle_rad: [0.035, 0.01, 0.015, 0.07]
  mental_rotation_noise_rad: [0.12, 0.04, 0.03, 0.25]
  mental_rotation_time_s: [0.25, 0.08, 0.05, 0.50]
  concurrency: [0.15, 0.10, 0.0, 0.5]
  hand_stiffness_N_per_m: [300.0, 80.0, 150.0, 600.0]
  hand_stiffness_Nm_per_rad: [3.0, 0.8, 1.5, 6.0]
  hand_damping_ratio: [0.6, 0.1, 0.3, 0.9]
  comfort_radius_m: [0.16, 0.03, 0.10, 0.25]
  comfort_rotation_rad: [0.8, 0.15, 0.5, 1.1]
  clutch_press_s: [0.15, 0.04, 0.08, 0.30]
  pv_max_displacement_m: [0.06, 0.015, 0.03, 0.10]
  pv_max_rotation_rad: [0.45, 0.1, 0.25, 0.8]
  pv_rise_s: [0.20, 0.05, 0.10, 0.35]
  accept_position_m: [0.008, 0.002, 0.004, 0.014]
  accept_angle_rad: [0.10, 0.025, 0.05, 0.17]
  pregrasp_height_m: [0.06, 0.015, 0.03, 0.10]

trial:
  time_limit_s: 120.0
  motion_threshold_m_s: 0.005
  motion_threshold_rad_s: 0.05
  log_decimation: 1
  log_enabled: true
