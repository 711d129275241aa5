# The search for a setting in which Theorem 2 visibly holds (README, "The ambition"):
# `mm-drake sweep scripts/ambition_sweep.yaml --out results/ambition`. Output scales of the two
# motion outputs crossed with the learning rate, on top of `working` (equal scales 15 at lr 5e-4
# was the first working setting).
trials: 250
workers: 2
variants:
  - {name: equal15, config: working, set: ["network.output_scale=[15, 15, 15, 15, 15]"]}
  - {name: motion3, config: working, set: ["network.output_scale=[15, 15, 15, 3, 3]"]}
  - {name: motion5, config: working, set: ["network.output_scale=[15, 15, 15, 5, 5]"]}
  - {name: motion8, config: working, set: ["network.output_scale=[15, 15, 15, 8, 8]"]}
grid:
  network.learning_rate: [0.0005, 0.002, 0.008, 0.02]
