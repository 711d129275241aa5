# The network for tasks that change (docs/BASELINES.md, tasks that change): `robust` at a
# tenth of its rate, halved by trial 11 and slower after (the harmonic schedule, n = 10), so
# that the weights settle on what the task family shares instead of chasing each new task.
# Chosen by scripts/transfer_tuning.py on the tuning seeds 100 and 101 of task-family's family
# (never the suites' seeds 0 to 4, never the UR5 pair): transfer 0.396 against ILC's 0.383 and
# robust's 3.5 (robust diverged at trial 43 of seed 101); the rate was the main factor (robust at
# a third, a thirtieth and a hundredth of its rate: 0.501, 0.621, 0.506).
base: robust
network:
  learning_rate: 9.0e-7
  rate_schedule: harmonic
  rate_trials: 10.0
