# mm-drake bench's quick suite: a first look in at most 10 minutes on 2 cores. The paper's pair
# (its `working` settings for the network law), the ideal plant and wear (friction growing 2 %
# per trial), seeds 0 and 1, 40 trials of 2 s. Changing anything here is a new version.
# quick-2 adds the transfer column: the paper's pair trained on 50 tasks drawn from its task
# family (named config task-family's: the goal 0 to 8 deg above (70, 60) deg per joint, one
# via-point, alpha x 0.8 to 1.25, lambda_1 x 0.5 to 1.5, 0 to 0.5 kg), then 10 held-out tasks
# with learning frozen, on the ideal plant, the draws seeded by the suite's seeds. Fixed before
# any law was scored on it (quick-1 had no transfer column).
# quick-3 hides the plant: per team and seed the true plant is drawn with a secret
# (mm_drake.experiment.hidden): masses and inertias x U(0.8, 1.2), a payload of U(0, 0.3) kg
# held in every trial, viscous friction U(0, 0.1) N m s/rad per joint; the same draw for every
# law and scenario of a seed. The secret is in bench.json only after the run. Fixed before any
# law was scored on it; the teams, scenarios, seeds and transfer column are quick-2's.
suite: quick-3
teams:
  - {name: paper, config: working, trials: 40}
scenarios: [ideal, wear]
seeds: [0, 1]
hidden: {mass_scale: 0.2, payload: 0.3, viscous: 0.1}
transfer:
  - name: paper
    trials: 60
    held_out: 10
    set:
      - "tasks.goal_offset_deg=[0.0, 8.0]"
      - "tasks.via_points=1"
      - "tasks.via_offset_deg=[0.0, 4.0]"
      - "tasks.alpha_scale=[0.8, 1.25]"
      - "tasks.lambda_scale=[0.5, 1.5]"
      - "tasks.payload_kg=[0.0, 0.5]"
