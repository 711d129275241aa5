# Theorem 2's proof assumes the weights change only from trial to trial. `network.update:
# per_trial` does exactly that (eq. 16's rate accumulates during the trial and is applied at
# its end): `mm-drake sweep scripts/per_trial_sweep.yaml --out results/per-trial`, then
# `mm-drake table ambition results/per-trial`.
trials: 250
workers: 2
variants:
  - {name: per_trial-motion3, config: working, set: ["network.update=per_trial"]}
  - {name: per_trial-equal15, config: working, set: ["network.update=per_trial",
                                                     "network.output_scale=[15, 15, 15, 15, 15]"]}
grid:
  network.learning_rate: [0.0002, 0.0005, 0.001]
