# Power of the paper's design against the number of subjects: the probability that a virtual
# study finds each of the paper's effects (p < 0.05 in the paper's direction).
#   nudge sweep configs/sweeps/power.yaml --out power     (about 8 min on 2 cores)
# The same as: nudge power --subject-counts 6:30:4 --replicates 100 --out power
name: power
study: {repetitions: 2}
factors:
  subjects: {from: 6, to: 30, step: 4}
replicates: 100
seed: 1
