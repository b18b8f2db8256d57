control:
  dt_s: 0.002
  velocity_scale: 1.0
scene:
  object: {x_m: 0.5, y_m: -0.1, yaw_deg: 90}
trial: {time_limit_s: 10}
