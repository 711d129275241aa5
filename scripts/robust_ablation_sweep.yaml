# Why `robust` is set as it is (README, "Beyond the paper"): each variant changes one of its
# settings, in the scenario where that setting matters (seed 0; the scenario overrides are those
# of scripts/comparison_sweep.yaml). `mm-drake sweep scripts/robust_ablation_sweep.yaml --out
# results/robust-ablation`, then `mm-drake table comparison results/robust-ablation`.
trials: 250
workers: 2
variants:
  - name: wear/robust
    config: robust
    set: ["scenario.friction_viscous=[0.5, 0.5, 0.5, 0.5, 0.5]",
          "scenario.friction_coulomb=[0.2, 0.2, 0.2, 0.2, 0.2]",
          "scenario.friction_growth=0.02"]
  - name: wear/one-rate-for-all-layers
    config: robust
    set: ["scenario.friction_viscous=[0.5, 0.5, 0.5, 0.5, 0.5]",
          "scenario.friction_coulomb=[0.2, 0.2, 0.2, 0.2, 0.2]",
          "scenario.friction_growth=0.02", "network.layer_rates=[1, 1, 1]"]
  - name: wear/output-scale-60
    config: robust
    set: ["scenario.friction_viscous=[0.5, 0.5, 0.5, 0.5, 0.5]",
          "scenario.friction_coulomb=[0.2, 0.2, 0.2, 0.2, 0.2]",
          "scenario.friction_growth=0.02", "network.output_scale=[60, 60, 60, 60, 60]",
          "network.learning_rate=6.25e-4", "network.layer_rates=[1, 1, 1]"]
  - name: wear/unequal-scales
    config: robust
    set: ["scenario.friction_viscous=[0.5, 0.5, 0.5, 0.5, 0.5]",
          "scenario.friction_coulomb=[0.2, 0.2, 0.2, 0.2, 0.2]",
          "scenario.friction_growth=0.02", "network.output_scale=[500, 500, 500, 100, 100]"]
  - name: noise/robust
    config: robust
    set: ["scenario.noise_q=0.0002", "scenario.noise_qdot=0.005",
          "scenario.noise_lambda=0.05", "force_sensor.time_constant=0.03"]
  - name: noise/estimated-acceleration
    config: robust
    set: ["scenario.noise_q=0.0002", "scenario.noise_qdot=0.005",
          "scenario.noise_lambda=0.05", "force_sensor.time_constant=0.03",
          "network.acceleration_input=estimated"]
  - name: noise/estimated+dead-zone4
    config: robust
    set: ["scenario.noise_q=0.0002", "scenario.noise_qdot=0.005",
          "scenario.noise_lambda=0.05", "force_sensor.time_constant=0.03",
          "network.acceleration_input=estimated", "network.dead_zone=4"]
  - name: noise/estimated+harmonic20
    config: robust
    set: ["scenario.noise_q=0.0002", "scenario.noise_qdot=0.005",
          "scenario.noise_lambda=0.05", "force_sensor.time_constant=0.03",
          "network.acceleration_input=estimated", "network.rate_schedule=harmonic",
          "network.rate_trials=20"]
  - name: noise/estimated+e-mod100
    config: robust
    set: ["scenario.noise_q=0.0002", "scenario.noise_qdot=0.005",
          "scenario.noise_lambda=0.05", "force_sensor.time_constant=0.03",
          "network.acceleration_input=estimated", "network.e_modification=100"]
  - name: noise/estimated+projection0.5
    config: robust
    set: ["scenario.noise_q=0.0002", "scenario.noise_qdot=0.005",
          "scenario.noise_lambda=0.05", "force_sensor.time_constant=0.03",
          "network.acceleration_input=estimated", "network.weight_bound=0.5"]
