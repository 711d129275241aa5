# mm-drake bench's full suite: for a Dask cluster (`--scheduler tcp://HOST:PORT`). The standard
# teams at the paper's 250 trials (three arms at 120, the spatial pair and the real-robot pairs
# at 60), every named scenario, ten seeds. Changing anything here is a new version.
# full-3 adds the real-loop scenario and pins the real-robot teams' other columns to the ideal
# loop, as standard-4 does.
suite: full-3
teams:
  - {name: paper, config: working, trials: 250}
  - {name: three-arms, config: three-arms, trials: 120}
  - {name: spatial-pair, config: spatial-pair, trials: 60}
  - name: ur5-pair
    config: ur5-pair
    trials: 60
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
    trials: 60
    set: *ideal-loop
  - name: baxter
    config: baxter
    trials: 60
    set: *ideal-loop
scenarios:
  - ideal
  - noise
  - wear
  - {name: payload, scenario: payload, set: ["scenario.payload_trial={middle}"]}
  - start-pose
  - real-loop
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
