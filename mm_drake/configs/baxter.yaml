# Baxter's two arms holding a box in front of the robot, in 3D under gravity
# (mm_drake/teams/baxter.yaml, example-robot-data's URDF unmodified: both arms from the one
# model on its torso, the head and the fingers held): 14 joints, 6 grasp constraints and 8
# independent joints (the left arm's 7 and the right arm's upper-arm roll, right.2). The box moves and turns
# while the squeeze along it rises to 10 N. The network's output_scale is in x order (the 6
# dependent joints right.0-5 first, then q2).
system: baxter
gains:
  kp: [50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0]
  kv: [15.0, 15.0, 15.0, 15.0, 15.0, 15.0, 15.0, 15.0]
  kf: [10.0, 10.0, 10.0, 10.0, 10.0, 10.0]
trajectory:
  q2_initial_deg: [-7.026, -5.496, -53.735, 34.087, -31.429, 99.821, -165.262, 53.76]
  q2_final_deg: [-13.026, -13.496, -59.735, 28.087, -37.429, 105.821, -171.262, 59.76]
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
