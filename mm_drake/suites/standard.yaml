# mm-drake bench's standard suite: about an hour on 2 cores (sized by the per-trial costs that
# scripts/bench_costs.py measures: BENCHMARK.md). Six teams (the paper's pair, three planar arms,
# the spatial pair and the three real-robot pairs from example-robot-data), four scenarios,
# five seeds; trials per team sized to the hour (standard-1 gave the paper's pair its 250 trials
# with three teams; with six, 100). The payload (1 kg at the held object) arrives at the middle
# trial of each team's run. Changing anything here is a new version.
suite: standard-2
teams:
  - {name: paper, config: working, trials: 100}
  - {name: three-arms, config: three-arms, trials: 40}
  - {name: spatial-pair, config: spatial-pair, trials: 20}
  - {name: ur5-pair, config: ur5-pair, trials: 20}
  - {name: panda-pair, config: panda-pair, trials: 20}
  - {name: baxter, config: baxter, trials: 20}
scenarios:
  - ideal
  - noise
  - wear
  - {name: payload, scenario: payload, set: ["scenario.payload_trial={middle}"]}
seeds: [0, 1, 2, 3, 4]
