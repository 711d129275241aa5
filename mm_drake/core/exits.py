"""What the `mm-drake` command promises: its exit codes and the fields `--seed` sets."""

EXIT_BAD_INPUT = 2
EXIT_DIVERGED = 3
EXIT_WRITE_FAILED = 4
# mm-drake sweep and bench on Dask (mm_drake.experiment.cluster)
EXIT_SCHEDULER_UNREACHABLE = 5
EXIT_NOT_DASK = 6
EXIT_WORKERS_LOST = 7
EXIT_CLUSTER_FAILED = 8
EXIT_UNVERIFIED = 9  # bench --verify: the directory does not verify
EXIT_INTERRUPTED = 130

# EXIT_CODES writes 5 to 8 as digits (the lines are full): tests/test_sweep_hardening.py checks them
EXIT_CODES = f"""exit codes:
  0    done
  {EXIT_BAD_INPUT}    bad input (a config, an option, a sweep file, a results directory): one line
       naming the field, the value and what is allowed; nothing is simulated
  {EXIT_DIVERGED}    a trial diverged (NaN, the constraint residual over its bound, a signal out of
       bounds, a singular pose): the finished trials, the diverged trial's log up to the stop
       (logs/diverged_trial_NNNN.npz), claims.md and the figures are kept
  {EXIT_WRITE_FAILED}    the results could not be written (a full disk, no permission): one line
       naming the file; the trials finished before it are kept; continue with --resume
  5    sweep, bench: the scheduler (--scheduler) cannot be reached: nothing listens there,
       no answer within --connect-timeout, an unknown host; nothing is run
  6    sweep, bench: what answers at --scheduler is not a Dask scheduler; nothing is run
  7    sweep, bench: no worker for --worker-timeout seconds (every worker lost): the sweep
       stops, the finished tasks are in the tables; run it again to resume the rest
  8    sweep, bench: the local cluster (--workers) did not start; nothing is run
  9    bench --verify: a file or a cell of the bench directory is not what its logs give
       (one line each, naming the file and the cell)
  {EXIT_INTERRUPTED}  interrupted (Ctrl-C or SIGTERM): the run stops once the current trial is
       on disk (at once on a second signal); continue with --resume"""

# What --seed sets: every random part of a run.
SEEDS = ("network.seed", "baseline.adaptive_seed", "scenario.noise_seed", "tasks.seed")
