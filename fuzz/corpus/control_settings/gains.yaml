dt_s: 0.001
velocity_scale: 0.9
joint_limit_cost: {k_h: 200.0, q_threshold_rad: 0.5}
coupling:
  shared_vv: {k_lambda: 3.0, cue_gain: 5.0}
