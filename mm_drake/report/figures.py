"""The paper's figures (section 6, Figs. 5-15) drawn from a results directory.

`make_figures(results_dir)` reads trials.csv, config.yaml and logs/trial_NNNN.npz (see
mm_drake.studies.run) and writes PNG and SVG files into results_dir/figures/:

  fig05_desired_tip_path      the desired path of the common tip, arms at the initial/final pose
  fig06_desired_lambda1       the desired lambda1 against time
  fig07_R55_trials_05_06      R(5,5) during trials 5 and 6, and the difference of its changes
  fig08_R55_trials_10_11      ... trials 10 and 11
  fig09_W25_trials_05_06      W(2,5) during trials 5 and 6
  fig10_W25_trials_10_11      ... trials 10 and 11
  fig11_control_error         mu_p = ||Delta v(p)|| against the trial p
  fig12_tip_path              the tip path at trial 1 and the last trial, with the desired one
  fig13_lambda1 .. fig15_lambda3   lambda1..3 at trial 1 and the last trial, with the desired
  summary_errors              position and force errors (L2 norms) against the trial
  transfer                    a task family's held-out trials: errors against trial with the
                              uncompensated loop's on the same tasks, ratio against distance

and, with animate=True, arms_trial_NNNN.gif for the first and the last logged trial
(mm_drake.report.animation) and trial_NNNN.html, a Meshcat recording, for every logged trial
(mm_drake.viewer.meshcat_scene). A figure whose logs are absent (no compensator, too few trials,
trials
not in keep_logs) is skipped. Only matplotlib's Agg canvas is used: pyplot's global state is never
touched.
"""

from __future__ import annotations

import pathlib
import re

import numpy as np

from ..core.metrics import NOISE, mu_rises
from ..core.out_dir import refuse_links_in
from ..experiment.results import Results, ResultsError
from .plotting import (
    COMMON_COLOR,
    DESIRED,
    FIRST,
    LAST,
    SQRT_S,
    arm_color,
    desired_task,
    draw_arms,
    draw_ground,
    new_figure,
    save_figure,
    task_label,
)

FORCE_COLORS = ("tab:red", "tab:orange", "tab:cyan", "tab:olive", "tab:pink", "tab:gray")

# ---------------------------------------------------------------- the figures


def fig05_desired_tip_path(results: Results) -> list[pathlib.Path]:
    d = desired_task(results.config)
    team = results.config.team()
    if team.dimension == 3:  # arms in 3D: their Meshcat recordings draw them
        return []
    fig, axes = new_figure(10.0, 4.4, 1, 2, width_ratios=(1.15, 1.0))
    ax = axes[0, 0]
    q_start, q_end = team.poses_along([d["q2"][:, 0], d["q2"][:, -1]])
    draw_arms(ax, q_start, team)
    draw_arms(ax, q_end, team, alpha=0.45, linestyle=(0, (4, 2)))
    draw_ground(ax, team)
    ax.plot(
        *d["tip"],
        color="crimson",
        linewidth=2.2,
        zorder=6,
        label="desired tip path (● start, ■ end)",
    )
    ax.plot(*d["tip"][:, 0], "o", color="crimson", markersize=6, zorder=7)
    ax.plot(*d["tip"][:, -1], "s", color="crimson", markersize=6, zorder=7)
    # legend proxies
    for index, label in enumerate(team.arm_labels):
        ax.plot([], [], color=arm_color(index), linewidth=3, label=label)
    ax.plot([], [], color=COMMON_COLOR, linewidth=5, label=team.object_label)
    ax.plot([], [], color="0.5", linewidth=2, linestyle=(0, (4, 2)), label="final pose (dashed)")
    ax.set_aspect("equal")
    points = np.vstack(
        [p for q in (q_start, q_end) for p, _ in team.drawing(q)] + [np.array(team.bases)]
    )
    low, high = points.min(axis=0), points.max(axis=0)
    ax.set_xlim(low[0] - 0.6, high[0] + 0.3)
    ax.set_ylim(min(low[1], 0.0) - 0.15, high[1] + 0.12 * (len(team.arm_labels) + 4))  # legend
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("(a) the arms at the initial (solid) and final (dashed) pose", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")

    ax = axes[0, 1]
    ax.plot(d["times"], d["tip"][0], color="tab:green", label="$x^d$ (tip)")
    ax.plot(d["times"], d["tip"][1], color="tab:purple", label="$y^d$ (tip)")
    ax.set_xlabel("time within the trial (s)")
    ax.set_ylabel("desired tip position (m)")
    ax.set_title("(b) desired tip coordinates against time", fontsize=9)
    ax.legend(fontsize=8)
    q0, qf = results.config.trajectory.q2_initial_deg, results.config.trajectory.q2_final_deg
    names = ", ".join(team.joint_names[j] for j in team.independent)
    fig.suptitle(
        f"Fig. 5. Desired task trajectory: {names} from "
        f"({', '.join(f'{x:g}°' for x in q0)}) to ({', '.join(f'{x:g}°' for x in qf)}),"
        f" α = {results.config.trajectory.alpha:g} 1/s"
    )
    return save_figure(fig, results.figures_dir, "fig05_desired_tip_path")


def fig06_desired_lambda1(results: Results) -> list[pathlib.Path]:
    d = desired_task(results.config)
    fig, axes = new_figure(6.4, 4.0)
    ax = axes[0, 0]
    ax.plot(d["times"], d["lambda"][0], color="black", linewidth=1.6, label=r"$\lambda_1^d$")
    ax.set_xlabel("time within the trial (s)")
    ax.set_ylabel(r"desired $\lambda_1$ (N)")
    ax.set_xlim(d["times"][0], d["times"][-1])
    ax.legend()
    fig.suptitle(r"Fig. 6. Desired trajectory of $\lambda_1$")
    return save_figure(fig, results.figures_dir, "fig06_desired_lambda1")


# Weights of Figs. 7-10: (name, layer index into the network, row, column), 1-based as the paper.
def _weight_index(spec, which: str):
    """Index into Theta of R(5,5) (2nd hidden layer's weights) or W(2,5) (output layer's), or
    None when the network has no such weight."""
    layers = len(spec.layer_shapes)
    if which == "R":
        layer, row, col = 1, 5, 5
        if layers < 3:  # R is the weight matrix into the second hidden layer
            return None
    else:
        layer, row, col = layers - 1, 2, 5
    rows, cols = spec.layer_shapes[layer]
    if row > rows or col > cols:
        return None
    return int(spec.weight(np.arange(spec.size, dtype=float), layer, row, col))


def network_spec(config):
    """The compensator's NetworkSpec (diagram.network_spec; no initial weights drawn), None
    without the paper's network."""
    from ..diagram.closed_loop import network_spec as spec

    return spec(config) if config.network.enabled else None


WEIGHT_FIGURES = (
    (7, "R", "R_{(5,5)}", (5, 6)),
    (8, "R", "R_{(5,5)}", (10, 11)),
    (9, "W", "W_{(2,5)}", (5, 6)),
    (10, "W", "W_{(2,5)}", (10, 11)),
)


def weight_figure(results: Results, number: int, which: str, tex: str, pair) -> list[pathlib.Path]:
    spec = network_spec(results.config)
    if spec is None:
        return []
    index = _weight_index(spec, which)
    logs = [results.log(trial) for trial in pair]
    if index is None or any(log is None or "weights" not in log for log in logs):
        return []
    if any(log["weights"].shape[0] != spec.size for log in logs):
        raise ResultsError(
            f"{results.root}: the logged weights have "
            f"{[log['weights'].shape[0] for log in logs]} rows, the config's "
            f"network {spec.size}"
        )
    p, q = pair
    (tp, wp), (tq, wq) = [(log["times"], log["weights"][index]) for log in logs]
    n = min(len(tp), len(tq))
    change_p, change_q = wp[:n] - wp[0], wq[:n] - wq[0]
    difference = change_q - change_p
    fig, axes = new_figure(6.4, 6.0, 2, 1, sharex=True)
    ax = axes[0, 0]
    both = np.concatenate([wp, wq])
    span, size = both.max() - both.min(), np.abs(both).max()
    if size > 0 and span < 1e-3 * size:
        # the weight barely moves against its size: draw it relative to its value at the
        # start of trial p, stated in the title, instead of an unreadable axis offset
        reference = wp[0]
        ylabel = f"${tex} - {tex}({p},0)$"
        title = (
            f"(a) ${tex}$ during trials {p} and {q}, relative to ${tex}({p},0)$ = {reference:.8g}"
        )
    else:
        reference, ylabel, title = 0.0, f"${tex}$", f"(a) ${tex}$ during trials {p} and {q}"
    ax.plot(tp, wp - reference, color="tab:red", label=f"trial {p}")
    ax.plot(tq, wq - reference, color="tab:blue", label=f"trial {q}")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9, pad=12)
    ax.legend(fontsize=8)
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3), useMathText=True)
    ax = axes[1, 0]
    largest_change = max(np.abs(change_p).max(), np.abs(change_q).max())
    label = f"max |Δ| = {np.abs(difference).max():.3g}"
    if largest_change > 0:
        label += (
            f" = {100 * np.abs(difference).max() / largest_change:.3g} % of the largest"
            f"\nchange within a trial ({largest_change:.3g})"
        )
    ax.plot(tp[:n], difference, color="black", label=label)
    ax.axhline(0.0, color="0.5", linewidth=0.8)
    ax.set_xlabel(r"time within the trial $\xi$ (s)")
    ax.set_ylabel(f"$\\Delta {tex}(\\xi)$")
    ax.set_title(
        f"(b) $\\Delta {tex}(\\xi) = [{tex}({q},\\xi) - {tex}({q},0)] - "
        f"[{tex}({p},\\xi) - {tex}({p},0)]$",
        fontsize=9,
        pad=12,
    )
    ax.set_xlim(tp[0], tp[n - 1])
    ax.legend(fontsize=8, loc="best")
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3), useMathText=True)
    fig.suptitle(
        f"Fig. {number}. Dynamics and difference between change of weight ${tex}$: "
        f"trials {p} and {q}",
        fontsize=11,
    )
    name = "R55" if which == "R" else "W25"
    return save_figure(fig, results.figures_dir, f"fig{number:02d}_{name}_trials_{p:02d}_{q:02d}")


def fig11_control_error(results: Results) -> list[pathlib.Path]:
    if not results.rows:
        return []
    trials = np.array([r["trial"] for r in results.rows])
    mu = np.array([r["mu"] for r in results.rows])
    fig, axes = new_figure(6.4, 4.2)
    ax = axes[0, 0]
    style = dict(marker="o", markersize=3) if len(trials) <= 60 else {}
    ax.plot(trials, mu, color="black", **style, label=r"$\mu_p$")
    rises = np.flatnonzero(mu_rises(mu)) + 1
    if rises.size:
        ax.plot(
            trials[rises],
            mu[rises],
            "v",
            color="tab:red",
            markersize=4,
            label=f"rise over the previous trial ({rises.size}; > {NOISE:g} relative)",
        )
    ax.set_xlabel("trial p")
    ax.set_ylabel(r"$\mu_p = \|\Delta v(p)\|_2$ (rad s$^{-3/2}$)")
    ax.set_ylim(0.0, 1.08 * mu.max())  # headroom: a flat mu would sit on the top spine
    ax.set_xlim(trials[0] - 0.5, trials[-1] + 0.5)
    ax.set_title(
        f"μ from {mu[0]:.3g} (trial {trials[0]}) to {mu[-1]:.3g} (trial {trials[-1]}),"
        f" min {mu.min():.3g} (trial {trials[mu.argmin()]})",
        fontsize=9,
    )
    ax.legend(fontsize=8)
    fig.suptitle(r"Fig. 11. Control error: $\mathcal{L}_2$-norm of $\Delta v$ against trial")
    return save_figure(fig, results.figures_dir, "fig11_control_error")


def _first_last(results: Results):
    """The trials drawn in Figs. 12-15: the first and the last logged trial (one if equal)."""
    first, last = results.first_trial, results.last_trial
    if first is None:
        return []
    return [first] if first == last else [first, last]


def fig12_tip_path(results: Results) -> list[pathlib.Path]:
    trials = _first_last(results)
    if not trials:
        return []
    reference_times = results.log(trials[0])["times"]
    d = desired_task(results.config, reference_times, trials[0])
    fig, axes = new_figure(10.0, 4.4, 1, 2, width_ratios=(1.0, 1.1))
    ax, ax_err = axes[0, 0], axes[0, 1]
    ax.plot(*d["tip"][:2], **DESIRED, label="desired", zorder=5)  # a 3D path: from above
    ax.plot(*d["tip"][:2, 0], "o", color="black", markersize=5)
    ax.plot(*d["tip"][:2, -1], "s", color="black", markersize=5)
    for trial, style in zip(trials, (FIRST, LAST)):
        log = results.log(trial)
        tips = log["tips"]
        desired = desired_task(results.config, log["times"], trial)
        if trial != trials[0] and results.config.tasks.kind == "family":  # its own path
            ax.plot(*desired["tip"][:2], **{**DESIRED, "alpha": 0.5})
        error_mm = 1000 * np.linalg.norm(tips - desired["tip"], axis=0)
        row = results.row(trial)
        extra = f" (‖q2$^d$ − q2‖ = {row['position_error']:.3g} rad {SQRT_S})" if row else ""
        extra = _with_task(results.config, trial, extra)
        ax.plot(*tips[:2], **style, label=f"trial {trial}{extra}")
        ax_err.plot(
            log["times"], error_mm, **style, label=f"trial {trial}: peak {error_mm.max():.3g} mm"
        )
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(
        f"(a) path of the {results.config.team().object_label}'s reference point (○ start, □ end)",
        fontsize=9,
    )
    ax.legend(fontsize=7)
    ax_err.set_xlabel("time within the trial (s)")
    ax_err.set_ylabel("tip position error |p − p$^d$| (mm)")
    ax_err.set_title("(b) distance of the tip from its desired position", fontsize=9)
    ax_err.set_ylim(bottom=0.0)
    ax_err.legend(fontsize=8)
    fig.suptitle(
        "Fig. 12. Position trajectory in task coordinates: "
        + " and ".join(f"trial {t}" for t in trials)
    )
    return save_figure(fig, results.figures_dir, "fig12_tip_path")


def _with_task(config, trial: int, extra: str) -> str:
    """A legend's text after 'trial p': the task it ran (a task family's), then `extra`."""
    label = task_label(config, trial)
    return f", {label}{extra}" if label else extra


def fig_lambda(results: Results, component: int) -> list[pathlib.Path]:
    trials = _first_last(results)
    if not trials:
        return []
    number = 13 + component
    unit = results.config.team().force_units()[component]
    fig, axes = new_figure(6.4, 4.2)
    ax = axes[0, 0]
    first_log = results.log(trials[0])
    ax.plot(
        first_log["times"],
        first_log["lambda_desired"][component],
        **DESIRED,
        label=f"desired $\\lambda_{component + 1}^d$",
        zorder=5,
    )
    for trial, style in zip(trials, (FIRST, LAST)):
        log = results.log(trial)
        row = results.row(trial)
        extra = (
            f" (‖e‖ = {row[f'force_error_lambda{component + 1}']:.3g} {unit} {SQRT_S})"
            if row
            else ""
        )
        extra = _with_task(results.config, trial, extra)
        if trial != trials[0] and results.config.tasks.kind == "family":
            ax.plot(log["times"], log["lambda_desired"][component], **{**DESIRED, "alpha": 0.5})
        ax.plot(log["times"], log["lambda"][component], **style, label=f"trial {trial}{extra}")
    ax.set_xlabel("time within the trial (s)")
    ax.set_ylabel(f"$\\lambda_{component + 1}$ ({unit})")
    ax.set_xlim(first_log["times"][0], first_log["times"][-1])
    ax.legend(fontsize=8)
    note = " (regulated to zero)" if component else ""
    fig.suptitle(
        f"Fig. {number}. Trajectory of $\\lambda_{component + 1}${note}: "
        + " and ".join(f"trial {t}" for t in trials)
    )
    return save_figure(fig, results.figures_dir, f"fig{number:02d}_lambda{component + 1}")


def summary_errors(results: Results) -> list[pathlib.Path]:
    if not results.rows:
        return []
    rows = results.rows
    trials = np.array([r["trial"] for r in rows])
    col = lambda name: np.array([r[name] for r in rows])  # noqa: E731
    fig, axes = new_figure(13.0, 4.2, 1, 3)
    ax = axes[0, 0]
    team = results.config.team()
    ax.plot(trials, col("position_error"), color="black", linewidth=1.8, label="q2 (all)")
    for k, joint in enumerate(team.independent, start=1):
        ax.plot(
            trials,
            col(f"position_error_q2{k}"),
            color=arm_color(k + 1),
            label=team.joint_names[joint],
        )
    ax.set_ylabel(f"‖q2$^d$ − q2‖$_2$ (rad {SQRT_S})")
    ax.set_title("(a) position error", fontsize=9)
    ax = axes[0, 1]
    ax.plot(trials, col("force_error"), color="black", linewidth=1.8, label="λ (all)")
    for k, unit in enumerate(team.force_units(), start=1):
        ax.plot(
            trials,
            col(f"force_error_lambda{k}"),
            color=FORCE_COLORS[(k - 1) % 6],
            label=f"λ{k} ({unit} {SQRT_S})",
        )
    ax.set_ylabel(f"‖λ$^d$ − λ‖$_2$ (N {SQRT_S}; moments: N m {SQRT_S})")
    ax.set_title("(b) force error", fontsize=9)
    ax = axes[0, 2]
    for name, label, color in (
        ("mu", "μ = ‖Δv‖", "0.4"),
        ("position_error", "position error", "tab:green"),
        ("force_error", "force error", "tab:red"),
    ):
        values = col(name)
        if values[0] > 0:
            ax.plot(trials, values / values[0], color=color, label=label)
    ax.axhline(1.0, color="0.5", linewidth=0.8)
    ax.set_ylabel(f"relative to trial {trials[0]}")
    ax.set_title("(c) each error over its value at the first trial", fontsize=9)
    for ax in axes.flat:
        ax.set_xlabel("trial p")
        ax.set_ylim(bottom=0.0)
        ax.legend(fontsize=8)
        ax.set_xlim(trials[0] - 0.5, trials[-1] + 0.5)
    fig.suptitle(
        r"Position and force errors ($\mathcal{L}_2$ norms over each trial) "
        "against trial"
    )
    return save_figure(fig, results.figures_dir, "summary_errors")


def time_at_limit(results: Results) -> list[pathlib.Path]:
    """A saturating real loop (docs/LOOP.md): the time each joint's commanded torque spent
    at its effort limit, trial by trial (trials.csv's time_at_limit_jN), and the limits."""
    rows = results.rows
    if not rows or "time_at_limit" not in rows[0]:
        return []
    team = results.config.team()
    trials = np.array([r["trial"] for r in rows])
    duration = results.config.simulation.trial_duration
    fig, axes = new_figure(8.0, 4.2)
    ax = axes[0, 0]
    for j, name in enumerate(team.joint_names, start=1):
        values = np.array([r[f"time_at_limit_j{j}"] for r in rows])
        if values.any():
            ax.plot(trials, values, marker=".", label=name)
    if not any(r["time_at_limit"] for r in rows):
        ax.text(0.5, 0.5, "no joint at its limit", transform=ax.transAxes, ha="center")
    else:
        ax.legend(fontsize=8)
    ax.set_ylim(0.0, duration)
    ax.set_xlim(trials[0] - 0.5, trials[-1] + 0.5)
    ax.set_xlabel("trial p")
    ax.set_ylabel("time at the effort limit (s of the trial)")
    ax.set_title(f"Time at the effort limits, each joint ({len(team.joint_names)} joints)")
    return save_figure(fig, results.figures_dir, "time_at_limit")


# ---------------------------------------------------------------- all of them


def make_figures(results_dir, animate: bool = True) -> list[pathlib.Path]:
    """Writes every figure the results directory allows into results_dir/figures/; returns the
    paths written (PNG and SVG of each figure, then the GIFs)."""
    results = Results(results_dir)
    refuse_links_in(results.root, results.figures_dir)  # nothing written through a link
    for trial in results.logged_trials:  # a damaged log stops before anything is drawn
        results.log(trial)
    paths = []
    paths += fig05_desired_tip_path(results)
    paths += fig06_desired_lambda1(results)
    for number, which, tex, pair in WEIGHT_FIGURES:
        paths += weight_figure(results, number, which, tex, pair)
    paths += fig11_control_error(results)
    paths += fig12_tip_path(results)
    for component in range(results.config.team().sizes.constraints):
        paths += fig_lambda(results, component)
    paths += summary_errors(results)
    paths += time_at_limit(results)
    paths += transfer_figures(results)
    drawn = _first_last(results)
    remove_stale_animations(results.figures_dir, drawn)
    team = results.config.team()
    if animate and team.dimension == 2:  # the planar GIFs; a 3D team has its recordings only
        from .animation import animate_trial

        for trial in drawn:
            paths.append(animate_trial(results, trial))
    if animate:
        from ..viewer.meshcat_scene import write_recordings

        # trial_NNNN.html of every kept trial; a task family's trials each show their own
        # desired path (the object point along the logged q2^d) and say which task they ran
        family = results.config.tasks.kind == "family"
        paths += write_recordings(
            results.root,
            team,
            desired_path=None
            if family
            else (lambda times: desired_task(results.config, times)["tip"]),
            captions={t: task_caption(results.config, t) for t in results.logged_trials}
            if family
            else None,
        )
    return paths


def task_caption(config, trial: int) -> str:
    """The line a family's recording shows: trial, phase and task, its goal and payload."""
    from ..config.resolve import resolve

    task = resolve(config).tasks.task(trial)
    goal = ", ".join(f"{x:.1f}" for x in task.goal_deg)
    return (
        f"trial {trial}: {task_label(config, trial)} (goal q2 = ({goal}) deg, "
        f"{len(task.via_deg)} via-point(s), alpha {task.alpha:.3g} 1/s, lambda^d "
        f"{task.lambda_final[0]:.3g}, payload {task.payload:.3g} kg)"
    )


def transfer_figures(results: Results) -> list[pathlib.Path]:
    """A task family with held-out tasks: (a) the position and force errors against trial,
    training then held out (learning frozen), with the uncompensated loop's on the held-out
    tasks; (b) each held-out task's error ratio against its distance from the training tasks
    (transfer.csv)."""
    from ..experiment.transfer import read_transfer_csv, transfer_score

    table = read_transfer_csv(results.root)
    if not table or not results.rows:
        return []
    rows = results.rows
    trials = np.array([r["trial"] for r in rows])
    held = np.array([r["trial"] for r in table])
    fig, axes = new_figure(13.0, 4.2, 1, 3)
    for ax, column, title in (
        (axes[0, 0], "position_error", f"(a) position error (rad {SQRT_S})"),
        (axes[0, 1], "force_error", f"(b) force error (N {SQRT_S})"),
    ):
        ax.axvspan(held.min() - 0.5, held.max() + 0.5, color="0.9", label="held out, frozen")
        ax.plot(trials, [r[column] for r in rows], color="black", marker=".", label="this law")
        ax.plot(
            held,
            [r[f"uncompensated_{column}"] for r in table],
            "x",
            color="tab:red",
            label="uncompensated, same tasks",
        )
        ax.set_xlabel("trial p (each its own task)")
        ax.set_title(title, fontsize=9)
        ax.set_ylim(bottom=0.0)
        ax.legend(fontsize=8)
    ax = axes[0, 2]
    ax.plot([r["distance"] for r in table], [r["ratio"] for r in table], "o", color="black")
    ax.axhline(1.0, color="0.5", linewidth=0.8, label="uncompensated")
    ax.set_xlabel("distance of the held-out task from the training tasks")
    ax.set_ylabel("sqrt(position ratio x force ratio)")
    ax.set_title(
        f"(c) held-out / uncompensated error (geometric mean {transfer_score(table):.3g})",
        fontsize=9,
    )
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=8)
    fig.suptitle("Transfer: training on a task family, then held-out tasks with learning frozen")
    return save_figure(fig, results.figures_dir, "transfer")


def remove_stale_animations(figures_dir: pathlib.Path, trials) -> list[pathlib.Path]:
    """Deletes the arms_trial_NNNN.gif of trials other than `trials` (the first and the last
    logged trial): after --resume extends a run, the earlier last trial's GIF is no longer one
    of the figures. Returns the paths deleted."""
    stale = [
        path
        for path in sorted(figures_dir.glob("arms_trial_*.gif"))
        if (match := re.fullmatch(r"arms_trial_(\d+)\.gif", path.name))
        and int(match.group(1)) not in set(trials)
    ]
    for path in stale:
        path.unlink()
    return stale
