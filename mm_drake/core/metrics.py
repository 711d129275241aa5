"""What a trial is measured by: L2 norms of the control, position and force errors (the paper's
mu_p and its section-6 error plots), peaks, and how a sequence of trials moves."""

from __future__ import annotations

import math

import numpy as np

# Relative change of mu below which a rise is floating-point noise (the paper's literal
# settings change mu by ~1e-15 per trial).
NOISE = 1e-9


def l2_norm(times, samples) -> float:
    """sqrt(integral of |x(t)|^2 dt) by the trapezoid rule; samples (n, len(times))."""
    samples = np.atleast_2d(samples)
    return math.sqrt(np.trapezoid((samples * samples).sum(axis=0), times))


def trial_metrics(times, q2, q2_desired, lambda_, lambda_desired, delta_v, residual) -> dict:
    """mu (the L2 norm of Delta_v, rad s^-2 s^0.5), the position error (of q2^d - q2, rad s^0.5)
    and the force error (of lambda^d - lambda, N s^0.5), in total and per component; the peak
    position error (deg) and force error; the peak constraint residual."""
    position = q2_desired - q2
    force = lambda_desired - lambda_
    metrics = {"mu": l2_norm(times, delta_v), "position_error": l2_norm(times, position)}
    for index, row in enumerate(position, start=1):
        metrics[f"position_error_q2{index}"] = l2_norm(times, row)
    metrics["force_error"] = l2_norm(times, force)
    for index, row in enumerate(force, start=1):
        metrics[f"force_error_lambda{index}"] = l2_norm(times, row)
    metrics["peak_position_error_deg"] = float(np.degrees(np.abs(position).max()))
    metrics["peak_force_error"] = float(np.abs(force).max())
    metrics["peak_residual"] = float(np.abs(residual).max())
    return metrics


def limit_time_metrics(time_at_limit) -> dict:
    """A trial's time at the effort limits (s per joint, a real loop's saturation): the longest
    of any joint (`time_at_limit`) and each joint's (`time_at_limit_j1` ...)."""
    times = np.asarray(time_at_limit, dtype=float)
    metrics = {"time_at_limit": float(times.max()) if times.size else 0.0}
    for index, value in enumerate(times, start=1):
        metrics[f"time_at_limit_j{index}"] = float(value)
    return metrics


def mu_rises(mu) -> np.ndarray:
    """Where mu rises over the previous trial by more than NOISE (relative): a mask of
    len(mu) - 1 entries, entry i for the step from trial i + 1 to trial i + 2."""
    mu = np.asarray(mu, dtype=float)
    return np.diff(mu) > NOISE * mu[:-1]


def trials_to_half(values) -> int | None:
    """The first trial whose value is at most half the first trial's (None if never)."""
    for index, value in enumerate(values):
        if value <= 0.5 * values[0]:
            return index + 1
    return None
