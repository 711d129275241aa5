# Why `robust` is set as it is (docs/BASELINES.md): each variant changes one of its
# settings, in the named scenario where that setting matters (seed 0; mm_drake/config/scenarios.py,
# the scenarios of scripts/comparison_sweep.yaml). `mm-drake sweep
# scripts/robust_ablation_sweep.yaml --out results/robust-ablation`, then `mm-drake table
# comparison results/robust-ablation`.
trials: 250
workers: 2
variants:
  - {name: robust, config: robust, scenario: wear}
  - {name: one-rate-for-all-layers, config: robust, scenario: wear,
     set: ["network.layer_rates=[1, 1, 1]"]}
  - {name: output-scale-60, config: robust, scenario: wear,
     set: ["network.output_scale=[60, 60, 60, 60, 60]", "network.learning_rate=6.25e-4",
           "network.layer_rates=[1, 1, 1]"]}
  - {name: unequal-scales, config: robust, scenario: wear,
     set: ["network.output_scale=[500, 500, 500, 100, 100]"]}
  - {name: robust, config: robust, scenario: noise}
  - {name: estimated-acceleration, config: robust, scenario: noise,
     set: ["network.acceleration_input=estimated"]}
  - {name: estimated+dead-zone4, config: robust, scenario: noise,
     set: ["network.acceleration_input=estimated", "network.dead_zone=4"]}
  - {name: estimated+harmonic20, config: robust, scenario: noise,
     set: ["network.acceleration_input=estimated", "network.rate_schedule=harmonic",
           "network.rate_trials=20"]}
  - {name: estimated+e-mod100, config: robust, scenario: noise,
     set: ["network.acceleration_input=estimated", "network.e_modification=100"]}
  - {name: estimated+projection0.5, config: robust, scenario: noise,
     set: ["network.acceleration_input=estimated", "network.weight_bound=0.5"]}
