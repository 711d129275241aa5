# The search for a setting in which Theorem 2 visibly holds (docs/AMBITION.md):
# `mm-drake sweep scripts/ambition_sweep.yaml --out results/ambition`, then `mm-drake table
# ambition results/ambition`. First, each over 5 seeds of the initial weights: `working`
# itself, `working` with each robust modification of eq. (16) (mm_drake.chain.learning_law), and
# `robust`. Then the first search (one seed each): output scales of the two motion outputs
# crossed with the learning rate, on top of `working` (equal scales 15 at lr 5e-4 was the first
# working setting).
trials: 250
workers: 2
variants:
  - {name: working, config: working, grid: {network.seed: [0, 1, 2, 3, 4]}}
  - {name: working+harmonic50, config: working,
     set: ["network.rate_schedule=harmonic", "network.rate_trials=50"],
     grid: {network.seed: [0, 1, 2, 3, 4]}}
  - {name: working+e-mod0.1, config: working,
     set: ["network.e_modification=0.1", "network.leakage_target=initial"],
     grid: {network.seed: [0, 1, 2, 3, 4]}}
  - {name: working+sigma1e-3, config: working,
     set: ["network.leakage=0.001", "network.leakage_target=initial"],
     grid: {network.seed: [0, 1, 2, 3, 4]}}
  - {name: working+probe, config: working, set: ["network.preconditioner=probe"],
     grid: {network.seed: [0, 1, 2, 3, 4]}}
  - {name: robust, config: robust, grid: {network.seed: [0, 1, 2, 3, 4]}}
  - {name: robust+harmonic50, config: robust,
     set: ["network.rate_schedule=harmonic", "network.rate_trials=50"],
     grid: {network.seed: [0, 1, 2, 3, 4]}}
  - {name: robust-lr3e-6, config: robust, set: ["network.learning_rate=3e-6"],
     grid: {network.seed: [0, 1, 2, 3, 4]}}
  - {name: robust-lr1.5e-6, config: robust, set: ["network.learning_rate=1.5e-6"],
     grid: {network.seed: [0, 1, 2, 3, 4]}}
  - {name: robust-lr3e-6+harmonic50, config: robust,
     set: ["network.learning_rate=3e-6", "network.rate_schedule=harmonic",
           "network.rate_trials=50"],
     grid: {network.seed: [0, 1, 2, 3, 4]}}
  - {name: equal15, config: working, set: ["network.output_scale=[15, 15, 15, 15, 15]"],
     grid: {network.learning_rate: [0.0005, 0.002, 0.008, 0.02]}}
  - {name: motion3, config: working, set: ["network.output_scale=[15, 15, 15, 3, 3]"],
     grid: {network.learning_rate: [0.0005, 0.002, 0.008, 0.02]}}
  - {name: motion5, config: working, set: ["network.output_scale=[15, 15, 15, 5, 5]"],
     grid: {network.learning_rate: [0.0005, 0.002, 0.008, 0.02]}}
  - {name: motion8, config: working, set: ["network.output_scale=[15, 15, 15, 8, 8]"],
     grid: {network.learning_rate: [0.0005, 0.002, 0.008, 0.02]}}