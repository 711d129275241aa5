"""The closed-chain equations of any team, the network, the learning law."""
