"""The diagram, the trials, results directories, sweeps and measurements."""
