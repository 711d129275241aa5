# mm-drake bench's standard suite: about an hour on 2 cores (estimated from measured per-trial
# costs: BENCHMARK.md). Three teams, four scenarios, five seeds; trials per team sized to the
# budget (the paper's 250 for its pair; the others at their configs' 30 and twice that). The
# payload (1 kg at the held object) arrives at the middle trial of each team's run.
# Changing anything here is a new version.
suite: standard-1
teams:
  - {name: paper, config: working, trials: 250}
  - {name: three-arms, config: three-arms, trials: 60}
  - {name: spatial-pair, config: spatial-pair, trials: 30}
  # The real-robot teams (UR5, Panda, Baxter from example-robot-data) go here once their
  # configs exist, e.g. `- {name: ur5-pair, config: ur5-pair, trials: 20}`; adding one makes
  # the suite standard-2.
scenarios:
  - ideal
  - noise
  - wear
  - {name: payload, scenario: payload, set: ["scenario.payload_trial={middle}"]}
seeds: [0, 1, 2, 3, 4]
