"""A spatial team's peak joint speeds and torques against its model files' limits (a URDF's
`<limit velocity=... effort=...>`), from a results directory's kept trial logs: the lines that
the claims report (mm_drake.report.claims) adds for a team of arms from model files.

The speed is the logged qdot. The torque is what the joints' motors apply, tau - G lambda =
M(q) qddot + h(q, qdot) + J(q)^T lambda (the plant's equation, true model), with qddot by
finite differences of the logged qdot (np.gradient over the log's samples) and lambda the
logged multipliers: a reconstruction at the log's sampling, good to the change of qddot over a
sample."""

from __future__ import annotations

import numpy as np

from ..teams.limits import joint_limits

__all__ = ["joint_limits", "limits_lines", "log_peaks"]


def log_peaks(team, log) -> tuple[np.ndarray, np.ndarray]:
    """(peak |qdot|, peak |motor torque|) per joint over one trial log (see the module)."""
    n = team.sizes.joints
    times = np.asarray(log["times"], float)
    state = np.asarray(log["state"], float)
    q, qdot = state[:n], state[n : 2 * n]
    qddot = np.gradient(qdot, times, axis=1) if len(times) > 1 else np.zeros_like(qdot)
    forces = np.asarray(log["lambda"], float)
    torque = np.zeros(n)
    for k in range(len(times)):
        M, h, _, J, _ = team.terms(q[:, k], qdot[:, k], team.true_parameters)
        torque = np.maximum(torque, np.abs(M @ qddot[:, k] + h + J.T @ forces[:, k]))
    return np.abs(qdot).max(axis=1), torque


def limits_lines(team, logs: dict) -> list[str]:
    """The report's lines: per joint, the peak speed and torque over the logs {trial: arrays}
    against its limits, and whether every one is within."""
    speed_limit, torque_limit = joint_limits(team)
    n = team.sizes.joints
    speed, torque = np.zeros(n), np.zeros(n)
    for log in logs.values():
        s, t = log_peaks(team, log)
        speed, torque = np.maximum(speed, s), np.maximum(torque, t)
    over = [
        team.joint_names[j]
        for j in range(n)
        if speed[j] > speed_limit[j] or torque[j] > torque_limit[j]
    ]
    verdict = "within" if not over else f"exceeded at {', '.join(over)}"
    lines = [
        f"- Joint limits (the model files' velocity and effort): {verdict} (peaks over the "
        f"logged trials {', '.join(str(t) for t in sorted(logs))}; largest share of a limit: "
        f"speed {_share(speed, speed_limit):.3g}, torque {_share(torque, torque_limit):.3g})"
    ]
    lines.append(
        "  peak speed / limit (rad/s), peak torque / limit (N m): "
        + "; ".join(
            f"{team.joint_names[j]} {speed[j]:.3g}/{speed_limit[j]:.3g}, "
            f"{torque[j]:.3g}/{torque_limit[j]:.3g}"
            for j in range(n)
        )
    )
    return lines


def _share(peaks, limits) -> float:
    finite = np.isfinite(limits) & (limits > 0)
    return float((peaks[finite] / limits[finite]).max()) if finite.any() else 0.0
