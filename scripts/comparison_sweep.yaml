# The comparison of the README (controllers x scenarios): `mm-drake sweep
# scripts/comparison_sweep.yaml --out results/comparison`, then
# `mm-drake table comparison results/comparison` prints the table. The scenarios are the named
# ones of mm_drake/named_scenarios.py (`mm-drake run --scenario NAME` runs one alone).
trials: 250
workers: 2
variants:
  - {name: none, config: no-compensator}
  - {name: exact, config: exact-model}
  - {name: network, config: working}
  - {name: ilc, config: ilc}
  - {name: adaptive, config: adaptive}
scenarios: [ideal, noise, wear, payload, start-pose]
