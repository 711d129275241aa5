# The controller given the true parameters, v = 0: eqs. (14)-(15) predict zero control error.
controller_parameters:
  three_link: [0.313, 0.625, 0.625, 4.168, 5.00, 9.168]
  two_link: [0.313, 0.625, 4.168]
network:
  enabled: false
