# mm-drake bench's standard suite: about an hour on 2 cores (sized by the per-trial costs that
# scripts/bench_costs.py measures: BENCHMARK.md). Six teams (the paper's pair, three planar arms,
# the spatial pair and the three real-robot pairs from example-robot-data), four scenarios,
# five seeds; trials per team sized to the hour (standard-1 gave the paper's pair its 250 trials
# with three teams; with six, 100). The payload (1 kg at the held object) arrives at the middle
# trial of each team's run. Changing anything here is a new version.
# standard-3 adds the transfer column (fixed before any law was scored on it): the paper's pair
# (60 trials, task-family's family) and the UR5 pair (30 trials: the goal within 5 deg of its
# task's per joint, one via-point within 3 deg of the way, alpha x 0.8 to 1.25, the squeeze x
# 0.5 to 1.5, 0 to 1 kg), the last 10 trials held out with learning frozen, on the ideal plant,
# the draws seeded by the suite's seeds.
# standard-4 adds the real-loop column (fixed before any law was scored on it): every team under
# the named scenario real-loop (docs/LOOP.md: 1 kHz, 1 + 1 ms delay, the URDF effort limits
# and joint friction where the team has model files, 2^17-count encoders, a 30 ms force sensor
# with 0.05 N noise). The real-robot configs ship that loop since standard-4; their other
# columns pin the paper's ideal loop (the teams' `set`), as standard-3 ran them. baxter's task
# moved within its effort limits (docs/ROBOTS.md), so its rows differ from standard-3's.
suite: standard-4
teams:
  - {name: paper, config: working, trials: 100}
  - {name: three-arms, config: three-arms, trials: 40}
  - {name: spatial-pair, config: spatial-pair, trials: 20}
  - name: ur5-pair
    config: ur5-pair
    trials: 20
    set: &ideal-loop  # the paper's loop (the named scenario ideal-loop)
      - "loop.rate=continuous"
      - "loop.measurement_delay=0.0"
      - "loop.actuation_delay=0.0"
      - "loop.saturation=none"
      - "loop.quantization=none"
      - "loop.force_noise=0.0"
      - "loop.friction=none"
      - "force_sensor.time_constant=0.0"
  - name: panda-pair
    config: panda-pair
    trials: 20
    set: *ideal-loop
  - name: baxter
    config: baxter
    trials: 20
    set: *ideal-loop
scenarios:
  - ideal
  - noise
  - wear
  - {name: payload, scenario: payload, set: ["scenario.payload_trial={middle}"]}
  - real-loop
seeds: [0, 1, 2, 3, 4]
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
  - name: ur5-pair
    trials: 30
    held_out: 10
    set:
      - "tasks.goal_offset_deg=[-5.0, 5.0]"
      - "tasks.via_points=1"
      - "tasks.via_offset_deg=[-3.0, 3.0]"
      - "tasks.alpha_scale=[0.8, 1.25]"
      - "tasks.lambda_scale=[0.5, 1.5]"
      - "tasks.payload_kg=[0.0, 1.0]"
