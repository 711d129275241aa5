# The nominal controller on Table I "Estimated", v = 0: the model error the network must learn.
network:
  enabled: false
