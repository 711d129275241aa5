# Baseline: Lewis's on-line adaptive network with e-modification (mm_drake.systems.adaptive), trained
# on Delta_v, 6-20-5 with normalised inputs, in the network's place.
network:
  enabled: false
  normalize_inputs: true
baseline:
  kind: adaptive
  adaptive_hidden: 20
  adaptive_F: 0.5
  adaptive_G: 0.5
  adaptive_kappa: 0.01
