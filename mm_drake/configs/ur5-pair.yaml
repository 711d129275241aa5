# Two UR5s holding a box in 3D under gravity (mm_drake/teams/ur5-pair.yaml, example-robot-data's
# URDF unmodified): the paper's method on 12 joints, 6 grasp constraints and 6 independent joints
# (the left arm's, which carries the box). The box moves about 0.1 m and turns while the squeeze
# along the box rises to 10 N.
system: ur5-pair
gains:
  kp: [50.0, 50.0, 50.0, 50.0, 50.0, 50.0]
  kv: [15.0, 15.0, 15.0, 15.0, 15.0, 15.0]
  kf: [10.0, 10.0, 10.0, 10.0, 10.0, 10.0]
trajectory:
  q2_initial_deg: [-162.732, -88.98, -114.892, 23.872, 72.732, 90.0]
  q2_final_deg: [-152.732, -80.98, -104.892, 15.872, 64.732, 96.0]
  lambda_initial: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  lambda_final: [10.0, 0.0, -9.81, 0.0, 0.0, 0.0]
network:
  enabled: true
  output_scale: [20.0, 60.0, 40.0, 10.0, 10.0, 5.0, 20.0, 60.0, 40.0, 10.0, 10.0, 5.0]
  init: glorot
  init_scale: [1.0, 1.0, 0.0]
  biases: true
  normalize_inputs: true
  learning_rate: 2.0e-3
trials: 30
# The real control loop (docs/LOOP.md; where each number comes from: docs/ROBOTS.md,
# "The real loop"). `--set loop.rate=continuous` with the delays, saturation, quantization,
# friction and force noise set back (docs/LOOP.md, "The ideal loop") gives the paper's.
loop:
  rate: sampled
  period: 0.001            # 1 kHz: Franka's FCI; faster than UR's RTDE (500 Hz e-Series)
  measurement_delay: 0.001 # one sample: the joint and force readings reach the controller late
  actuation_delay: 0.001   # one sample: the torque computed at t_k acts from t_k+1
  saturation: urdf         # the URDF's <limit effort>
  quantization: encoder
  encoder_counts: 131072   # 2^17 counts per revolution (17-bit absolute encoders)
  force_noise: 0.05        # N (N m), white, on top of the scenario's
  friction: urdf           # the URDF's <dynamics damping friction>, unmodelled
force_sensor:
  time_constant: 0.03      # a first-order F/T filter; the explicit force law reads it
