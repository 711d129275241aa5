# The comparison of the README (controllers x scenarios): `mm-drake sweep
# scripts/comparison_sweep.yaml --out results/comparison`, then
# `python scripts/comparison_table.py results/comparison` prints the table.
trials: 250
workers: 2
variants:
  - {name: none, config: no-compensator}
  - {name: exact, config: exact-model}
  - {name: network, config: working}
  - {name: ilc, config: ilc}
  - {name: adaptive, config: adaptive}
scenarios:
  - {name: ideal}
  - name: noise
    set: ["scenario.noise_q=0.0002", "scenario.noise_qdot=0.005", "scenario.noise_lambda=0.05",
          "force_sensor.time_constant=0.03"]
  - name: wear
    set: ["scenario.friction_viscous=[0.5, 0.5, 0.5, 0.5, 0.5]",
          "scenario.friction_coulomb=[0.2, 0.2, 0.2, 0.2, 0.2]", "scenario.friction_growth=0.02"]
  - name: payload
    set: ["scenario.payload_mass=1.0", "scenario.payload_trial=125"]
  - name: start-pose
    set: ["scenario.initial_offset_deg=[2.0, -2.0]"]
