# A compensator without state (mm_drake/examples/feedback.py): extra PD feedback on q2,
# on the loop of `no-compensator`.
base: no-compensator
baseline:
  kind: custom
  factory: "mm_drake.examples.feedback:make_compensator"
  parameters: {kp: 25.0, kd: 5.0}
