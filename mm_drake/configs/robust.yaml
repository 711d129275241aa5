# The paper's network with a learning law that survives wear and noise (docs/BASELINES.md, "A
# learning law that survives wear and noise"). Deviations from `working`, each measured:
# - output_scale 500 on all five outputs: under `wear` the compensation v reaches 119 rad/s^2
#   at trial 250 (capped at 15, `working` stops in trial 1; at 60, the run stops at trial 196);
#   equal scales keep the network's output-space gain isotropic (unequal scales, (500, 500, 500,
#   100, 100), stop in trial 1 of `wear`); at 500 the output tanh stays near its linear range.
# - learning_rate 9e-6 with layer_rates (100, 100, 1): the output layer's gain lambda c^2 = 2.25
#   and the hidden layers' lambda c 100 = 0.45, the balance of Lewis's F = G = 0.5 (mm_drake.
#   adaptive); with one rate for all layers the hidden features hardly move and the network
#   falls behind the growing friction.
# - acceleration_input desired: the estimated acceleration carries the same measurement noise
#   as Delta_v, which biases eq. (16)'s gradient; under `noise` the weights then drift and the
#   run stops at trial 53 (63 with the e-modification; with a dead zone, a harmonic schedule or
#   a tighter projection it finishes, but its force error grows 2.5 to 5.8-fold).
# - weight_bound 2 around the initial weights (the projection): a bound on the weights that the
#   runs measured never reach (|Theta - Theta_0| <= 1.17 in all 25 runs of the comparison).
network:
  enabled: true
  output_scale: [500.0, 500.0, 500.0, 500.0, 500.0]
  init: glorot
  init_scale: [1.0, 1.0, 0.0]
  biases: true
  normalize_inputs: true
  learning_rate: 9.0e-6
  layer_rates: [100.0, 100.0, 1.0]
  acceleration_input: desired
  leakage_target: initial
  weight_bound: 2.0
