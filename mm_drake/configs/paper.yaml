# The paper's literal settings (section 6): 6-20-20-5, g = c tanh with c = 1 in the hidden
# layers and (30, 25, 5, 30, 25) at the output, no biases, uniform initial weights of order
# 1e-5, lambda_n = 5e-5, a fixed 5 ms step. All defaults of mm_drake.config.schema.Config.
network:
  enabled: true
