"""Trials run and reported: run_experiment (what `mm-drake run` writes), the bench."""
