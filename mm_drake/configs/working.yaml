# The best setting found (see README, "What we changed and why"). Deviations from `paper`:
# - output_scale 15 on all five outputs: above max |eta| ~ 11 without compensation, so no output
#   saturates (the paper's c3 = 5 clips eta3 ~ 10.7); the paper's unequal scales oscillate.
# - init glorot for the hidden layers and 0 for the output layer: the paper's all-small weights
#   are a saddle point of a bias-free network (a weight change of ~3e-12 per trial).
# - normalize_inputs and biases (starting at 0): with them mu never rose in 250 trials.
# - learning_rate 5e-4: ten times the paper's, still well inside Proposition 1's regime.
network:
  enabled: true
  output_scale: [15.0, 15.0, 15.0, 15.0, 15.0]
  init: glorot
  init_scale: [1.0, 1.0, 0.0]
  biases: true
  normalize_inputs: true
  learning_rate: 5.0e-4
