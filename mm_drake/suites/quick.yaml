# mm-drake bench's quick suite: a first look in at most 10 minutes on 2 cores. The paper's pair
# (its `working` settings for the network law), the ideal plant and wear (friction growing 2 %
# per trial), seeds 0 and 1, 40 trials of 2 s. Changing anything here is a new version.
suite: quick-1
teams:
  - {name: paper, config: working, trials: 40}
scenarios: [ideal, wear]
seeds: [0, 1]
