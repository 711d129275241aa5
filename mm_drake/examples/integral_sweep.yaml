# The integral law of mm_drake/examples/integral.py against the network (docs/BASELINES.md,
# "Your own compensator against the network"): `mm-drake sweep mm_drake/examples/integral_sweep.yaml --out results/integral`,
# then `mm-drake table comparison results/integral`.
trials: 50
workers: 2
variants:
  - {name: network, config: working}
  - {name: none, config: no-compensator}
  - {name: integral-k2, config: integral.yaml, set: "baseline.parameters.gain=2"}
  - {name: integral-k10, config: integral.yaml, set: "baseline.parameters.gain=10"}
  - {name: integral-k50, config: integral.yaml, set: "baseline.parameters.gain=50"}
  - {name: integral-k100, config: integral.yaml, set: "baseline.parameters.gain=100"}
  - {name: integral-k200, config: integral.yaml, set: "baseline.parameters.gain=200"}
