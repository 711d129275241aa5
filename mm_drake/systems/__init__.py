"""The Drake systems of Figure 1: plant, controller, compensators, faults."""
