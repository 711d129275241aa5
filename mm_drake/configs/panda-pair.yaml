# Two Franka Pandas holding a box in 3D under gravity (mm_drake/teams/panda-pair.yaml,
# example-robot-data's URDF unmodified, the fingers held open): a redundant team, 14 joints,
# 6 grasp constraints and 8 independent joints (the left arm's 7 and the right arm's flange
# roll). The box moves and turns while the squeeze along the box rises to 10 N. The network's
# output_scale is in x order (the 6 dependent joints right.0-5 first, then q2): the dependent
# entries are large because Delta_v's force part, M~^-1 (I + Kf) J1^T (lambda^d - lambda), is
# large for the Panda's light links (RMS 8 to 53 rad/s^2 in a first trial).
system: panda-pair
gains:
  kp: [50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0]
  kv: [15.0, 15.0, 15.0, 15.0, 15.0, 15.0, 15.0, 15.0]
  kf: [10.0, 10.0, 10.0, 10.0, 10.0, 10.0]
trajectory:
  q2_initial_deg: [77.345, -48.77, -68.507, -130.671, -156.0, 146.729, -21.297, 152.665]
  q2_final_deg: [85.345, -40.77, -60.507, -122.671, -148.0, 140.729, -15.297, 146.665]
  lambda_initial: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  lambda_final: [10.0, 0.0, -4.9, 0.0, 0.0, 0.0]
network:
  enabled: true
  output_scale: [20.0, 40.0, 10.0, 20.0, 50.0, 25.0, 1.0, 2.0, 3.0, 1.0, 10.0, 8.0, 5.0, 8.0]
  init: glorot
  init_scale: [1.0, 1.0, 0.0]
  biases: true
  normalize_inputs: true
  learning_rate: 1.0e-4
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
