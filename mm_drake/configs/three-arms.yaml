# Three planar arms holding one bar (mm_drake/teams/three-arms.yaml): the paper's method on a
# team of 9 joints, 6 closure constraints and 3 independent joints (the left arm's). The bar
# moves by (-20, 25, -5) deg of the left arm's joints in 2 s while the middle and right arms
# squeeze it (lambda^d: 5 N and 10 N along the bar). The network: `working`'s settings, sized
# 9-20-20-9, output scale 5 on every output (above max |Delta_v| ~ 3.6 without compensation).
system: three-arms
gains:
  kp: [50.0, 50.0, 50.0]
  kv: [10.0, 15.0, 20.0]
  kf: [10.0, 10.0, 10.0, 10.0, 10.0, 10.0]
trajectory:
  q2_initial_deg: [80.0, 30.0, -20.0]
  q2_final_deg: [60.0, 55.0, -25.0]
  lambda_initial: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  lambda_final: [5.0, 0.0, 0.0, 10.0, 0.0, 0.0]
network:
  enabled: true
  output_scale: [5.0, 5.0, 5.0, 5.0, 5.0, 5.0, 5.0, 5.0, 5.0]
  init: glorot
  init_scale: [1.0, 1.0, 0.0]
  biases: true
  normalize_inputs: true
  learning_rate: 8.0e-3
trials: 30
