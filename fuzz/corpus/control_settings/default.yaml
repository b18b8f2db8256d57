dt_s: 0.001
velocity_scale: 0.5
max_tool_speed_m_s: 0.25
max_tool_rate_rad_s: 1.0
joint_limit_cost: {k_h: 20.0, q_threshold_rad: 0.35}
approach: {k_gain: 1.0, d_min_m: 0.02, hold_distance_m: 0.10}
coupling:
  shared_pv: {k_lambda: [2.0, 1.5, 2.0, 2.0], k_spring: [100, 100, 100, 1, 1, 1], b_damping: [8, 8, 8, 0.05, 0.05, 0.05]}
  shared_vv: {k_lambda: [1.0, 1.0, 1.0, 1.0], b_damping: [5, 5, 5, 0.03, 0.03, 0.03]}
  teleop_pv: {k_lambda: [2.0, 2.0, 2.0, 1.5, 1.5, 1.5], k_spring: [100, 100, 100, 1, 1, 1], b_damping: [8, 8, 8, 0.05, 0.05, 0.05]}
  teleop_vv: {k_lambda: [1, 1, 1, 1, 1, 1], b_damping: [5, 5, 5, 0.03, 0.03, 0.03]}

