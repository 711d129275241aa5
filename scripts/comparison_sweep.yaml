# The comparison of docs/BASELINES.md (controllers x scenarios): `mm-drake sweep
# scripts/comparison_sweep.yaml --out results/comparison`, then `mm-drake table comparison
# results/comparison` prints the table (median [min, max] over the seeds where a variant has
# several; OUT/seeds.csv holds the same aggregate). none, exact and ilc have no random draw;
# the networks run with 5 seeds of their initial weights. The scenarios are the named ones of
# mm_drake/config/scenarios.py (`mm-drake run --scenario NAME` runs one alone).
trials: 250
workers: 2
variants:
  - {name: none, config: no-compensator}
  - {name: exact, config: exact-model}
  - {name: network, config: working, grid: {network.seed: [0, 1, 2, 3, 4]}}
  - {name: ilc, config: ilc}
  - {name: adaptive, config: adaptive, grid: {baseline.adaptive_seed: [0, 1, 2, 3, 4]}}
  - {name: robust, config: robust, grid: {network.seed: [0, 1, 2, 3, 4]}}
scenarios: [ideal, noise, wear, payload, start-pose]
