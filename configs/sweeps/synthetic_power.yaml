# A check of the power machinery: synthetic studies whose completion-time involvement effect
# has a known standardised size (dz = -0.8, shared faster); the report draws the analytic power
# of the paired t test beside the Monte Carlo estimate (docs/sweep.md, "Power").
#   nudge sweep configs/sweeps/synthetic_power.yaml --out synthetic     (seconds)
name: synthetic-power
kind: synthetic
synthetic: {dz: {time.involvement: -0.8}}
factors:
  subjects: {from: 4, to: 24, step: 2}
replicates: 1000
seed: 1
