# Baseline: P-type iterative learning control on Delta_v (mm_drake.systems.ilc), in the network's place.
network:
  enabled: false
baseline:
  kind: ilc
  ilc_gain: 0.5
  ilc_window: 5
