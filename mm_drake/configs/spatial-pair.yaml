# Two 6-joint arms holding a box in 3D under gravity (mm_drake/teams/spatial-pair.yaml): the
# paper's method on 12 joints, 6 grasp constraints and 6 independent joints (the left arm's,
# which carries the box).
system: spatial-pair
gains:
  kp: [50.0, 50.0, 50.0, 50.0, 50.0, 50.0]
  kv: [15.0, 15.0, 15.0, 15.0, 15.0, 15.0]
  kf: [10.0, 10.0, 10.0, 10.0, 10.0, 10.0]
trajectory:
  q2_initial_deg: [0.0, 11.3, 100.0, 0.0, -21.3, 0.0]
  q2_final_deg: [10.0, 20.0, 88.0, 8.0, -12.0, 6.0]
  lambda_initial: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  lambda_final: [10.0, 0.0, -9.81, 0.0, 0.0, 0.0]
network:
  enabled: true
  output_scale: [5.0, 40.0, 30.0, 45.0, 60.0, 55.0, 3.0, 3.0, 5.0, 15.0, 45.0, 15.0]
  init: glorot
  init_scale: [1.0, 1.0, 0.0]
  biases: true
  normalize_inputs: true
  learning_rate: 2.0e-3
trials: 30
