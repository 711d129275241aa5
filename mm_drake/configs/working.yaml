# The best setting found for the paper's experiment (docs/CHANGES.md).
# Deviations from `paper`, each motivated by a measurement (sweeps in docs/AMBITION.md):
# - init glorot for the hidden layers, 0 for the output layer: the paper's all-small weights
#   are a saddle point of a bias-free network (its weights change by ~3e-12 per trial and mu
#   does not move).
# - biases (starting at 0) and normalize_inputs (centre and half-range of each input over the
#   task): each input then spans [-1, 1] and the tanh units are not saturated.
# - output_scale (15, 15, 15, 3, 3): 15 is above max |eta| ~ 11 without compensation, so no
#   output clips (the paper's c3 = 5 clips eta3 ~ 10.7); the motion outputs at 3 learn slower,
#   which removed nearly all rises of mu (docs/AMBITION.md, the table: at lr 8e-3, 1 rise in 250
#   trials with 3, 22 with 5, 30 with 8, 17 with all five at 15).
# - learning_rate 8e-3 (160 x the paper's): the network learns much within trial 1; with it mu
#   rises only once (trial 2) in 250 trials and falls to 0.18 of trial 1.
network:
  enabled: true
  output_scale: [15.0, 15.0, 15.0, 3.0, 3.0]
  init: glorot
  init_scale: [1.0, 1.0, 0.0]
  biases: true
  normalize_inputs: true
  learning_rate: 8.0e-3
