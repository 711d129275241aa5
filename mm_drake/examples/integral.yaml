# Your own compensator from a config (mm_drake.systems.custom): the integral law v' = k Delta_v of
# mm_drake/examples/integral.py in the compensator's place, on the loop of `no-compensator`
# (the paper's controller on Table I "Estimated", network off).
base: no-compensator
baseline:
  kind: custom
  factory: "mm_drake.examples.integral:make_compensator"
  parameters: {gain: 10.0}
