# The `transfer` network on a task family of the paper's pair (mm_drake/config/tasks.py): each
# training trial runs a new task drawn around `working`'s: the goal 0 to 8 deg above (70, 60)
# deg per joint, one via-point 0 to 4 deg above the way there (pick, carry, place), the speed
# alpha x 0.8 to 1.25, the squeeze force lambda_1 x 0.5 to 1.5 and a payload of 0 to 0.5 kg at
# the common tip; the last 10 trials run held-out tasks from the same family with learning
# frozen, measured against the uncompensated loop on the same tasks (transfer.csv, the claims'
# Transfer line). Above (70, 60): below it the uncompensated loop on the paper's estimated model
# diverges within 2 deg (docs/BASELINES.md, tasks that change).
base: transfer
trials: 60
tasks:
  kind: family
  seed: 0
  held_out: 10
  goal_offset_deg: [0.0, 8.0]
  via_points: 1
  via_offset_deg: [0.0, 4.0]
  alpha_scale: [0.8, 1.25]
  lambda_scale: [0.5, 1.5]
  payload_kg: [0.0, 0.5]
