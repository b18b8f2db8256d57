# Which model assumptions do the virtual study's conclusions rest on? Three settings of the
# operator model and of the setup, crossed; the report's sensitivity figure shows which moves
# each effect most.
#   nudge sweep configs/sweeps/sensitivity.yaml --out sensitivity     (about 4 min on 2 cores)
name: sensitivity
study: {subjects: 10, repetitions: 2}
factors:
  # camera noise on the block's pose (m): none, 3 mm, 1 cm
  scene.sensor.noise_position_m: [0, 0.003, 0.01]
  # the operators' motor noise (population [mean, sd, min, max]; docs/operator_model.md)
  operator.motor_noise: [[0.05, 0.015, 0.02, 0.10], [0.08, 0.02, 0.03, 0.15], [0.12, 0.03, 0.05, 0.22]]
  # the autonomy's gain k_G (eq. 2, 1/s)
  control.approach.k_gain: [0.5, 1.0, 2.0]
replicates: 10
seed: 1
