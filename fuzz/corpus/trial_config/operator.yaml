operator:
  motor_noise: [0.1, 0.0, 0.1, 0.1]
master:
  mass: 0.5
