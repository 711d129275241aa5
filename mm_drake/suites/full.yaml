# mm-drake bench's full suite: for a Dask cluster (`--scheduler tcp://HOST:PORT`). The standard
# teams at the paper's 250 trials (three arms at 120, the spatial pair and the real-robot pairs
# at 60), every named scenario, ten seeds. Changing anything here is a new version.
suite: full-2
teams:
  - {name: paper, config: working, trials: 250}
  - {name: three-arms, config: three-arms, trials: 120}
  - {name: spatial-pair, config: spatial-pair, trials: 60}
  - {name: ur5-pair, config: ur5-pair, trials: 60}
  - {name: panda-pair, config: panda-pair, trials: 60}
  - {name: baxter, config: baxter, trials: 60}
scenarios:
  - ideal
  - noise
  - wear
  - {name: payload, scenario: payload, set: ["scenario.payload_trial={middle}"]}
  - start-pose
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
