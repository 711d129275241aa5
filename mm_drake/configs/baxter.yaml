# Baxter's two arms holding a box in front of the robot, in 3D under gravity
# (mm_drake/teams/baxter.yaml, example-robot-data's URDF unmodified: both arms from the one
# model on its torso, the head and the fingers held): 14 joints, 6 grasp constraints and 8
# independent joints (the left arm's 7 and the right arm's upper-arm roll, right.2). The box (at
# 0.7 0 0.45 m, within the shoulders' effort limits: mm_drake/teams/baxter.yaml) moves and turns
# while the squeeze along it rises to 10 N. The network's output_scale is in x order (the 6
# dependent joints right.0-5 first, then q2).
system: baxter
gains:
  kp: [50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0]
  kv: [15.0, 15.0, 15.0, 15.0, 15.0, 15.0, 15.0, 15.0]
  kf: [10.0, 10.0, 10.0, 10.0, 10.0, 10.0]
trajectory:
  q2_initial_deg: [11.245, -28.781, -60.514, 71.453, -38.495, 87.71, -165.164, 110.219]
  q2_final_deg: [5.245, -36.781, -66.514, 65.453, -44.495, 93.71, -171.164, 116.219]
  lambda_initial: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  lambda_final: [0.0, 10.0, -4.9, 0.0, 0.0, 0.0]
network:
  enabled: true
  output_scale: [5.0, 20.0, 10.0, 5.0, 5.0, 15.0, 1.0, 3.0, 5.0, 2.0, 5.0, 2.0, 4.0, 5.0]
  init: glorot
  init_scale: [1.0, 1.0, 0.0]
  biases: true
  normalize_inputs: true
  learning_rate: 5.0e-4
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
