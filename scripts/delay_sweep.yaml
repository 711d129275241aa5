# The delay study of docs/ROBOTS.md ("How much delay breaks it"): ur5-pair with its shipped
# real loop (1 kHz, 1 ms measurement delay, saturation, encoders, URDF friction, force noise),
# the actuation delay from 1 ms to 12 ms, 10 trials each. The linear model of the sampled force
# loop (mm_drake.config.loop.force_loop_radius) puts the edge at a total delay of about 5 ms
# (Kf = 10, a 30 ms force sensor). Fixed before it was run. `mm-drake sweep
# scripts/delay_sweep.yaml --out results/delay`, then `mm-drake table delay results/delay`.
trials: 10
workers: 2
variants:
  - name: ur5-pair
    config: ur5-pair
    grid:
      loop.actuation_delay: [0.001, 0.002, 0.003, 0.004, 0.005, 0.006, 0.008, 0.012]
scenarios: [ideal]
