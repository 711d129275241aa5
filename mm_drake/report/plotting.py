"""Plotting helpers shared by the figures, the animations and the sweep figures: styles, a
figure on matplotlib's Agg canvas (pyplot's global state is never touched), saving as PNG and
SVG, the arms drawn at a pose, and the desired task sampled for plotting."""

from __future__ import annotations

import pathlib

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..config.schema import Config
from ..teams.planar import PAPER_TEAM

DESIRED = dict(color="black", linestyle="--", linewidth=1.4)
FIRST = dict(color="tab:red", linewidth=1.4)
LAST = dict(color="tab:blue", linewidth=1.4)
ARM_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown")
COMMON_COLOR = "0.35"
SQRT_S = r"s$^{1/2}$"


def desired_task(config: Config, times=None, trial: int = 1) -> dict:
    """The desired task of trial `trial` (config.tasks: a task family's trials each have their
    own) sampled at `times` (default: the trial at the publish period): times, q2 (k, samples)
    rad, tip (2, samples) m (the object's reference point through the closed chain), lambda
    (m, samples)."""
    from ..config.resolve import resolve
    from ..diagram.closed_loop import desired_force, desired_motion

    resolved = resolve(config)
    config = resolved.config
    task = resolved.tasks.task(min(trial, config.trials))

    s = config.simulation
    if times is None:
        count = int(round(s.trial_duration / s.publish_period))
        times = np.linspace(0.0, count * s.publish_period, count + 1)
    team = config.team()
    q2 = np.array([desired_motion(resolved, t, task)[0] for t in times]).T
    lam = np.array([desired_force(resolved, t, task) for t in times]).T
    tip = np.array([team.object_point(q) for q in team.poses_along(q2.T)]).T
    return {"times": np.asarray(times, float), "q2": q2, "tip": tip, "lambda": lam}


def new_figure(width=6.4, height=4.2, rows=1, cols=1, **kwargs):
    """(figure, axes (rows x cols)) with a light grid, on the Agg canvas."""
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, squeeze=False, **kwargs)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    return fig, axes


def save_figure(fig, directory: pathlib.Path, stem: str) -> list[pathlib.Path]:
    """Writes DIRECTORY/STEM.png and .svg; returns their paths."""
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    # constrained layout needs two passes to settle (axis offset texts, shared axes): one here,
    # one in the PNG's savefig; the SVG then reuses that layout.
    fig.get_layout_engine().execute(fig)
    for suffix, options in ((".png", dict(dpi=150)), (".svg", {})):
        path = directory / f"{stem}{suffix}"
        fig.savefig(path, **options)
        paths.append(path)
        fig.set_layout_engine("none")
    return paths


def draw_arms(ax, q, team=None, alpha=1.0, linestyle="-"):
    """The team at pose q (default: the paper's pair): each arm's links in its colour, the held
    object as one grey bar. Returns the line artists (arms, then the object)."""
    team = PAPER_TEAM if team is None else team
    kw = dict(alpha=alpha, linestyle=linestyle, solid_capstyle="round")
    lines = []
    for points, arm in team.drawing(q):
        if arm is None:
            lines.append(
                ax.plot(points[:, 0], points[:, 1], color=COMMON_COLOR, linewidth=5, **kw)[0]
            )
        else:
            lines.append(
                ax.plot(
                    points[:, 0],
                    points[:, 1],
                    color=arm_color(arm),
                    linewidth=3,
                    marker="o",
                    markersize=4,
                    **kw,
                )[0]
            )
    return lines


def arm_color(index: int) -> str:
    return ARM_COLORS[index % len(ARM_COLORS)]


def draw_ground(ax, team=None):
    team = PAPER_TEAM if team is None else team
    for x, y in team.bases:
        ax.plot([x], [y], marker="^", markersize=11, color="black", zorder=5)
    ax.axhline(min(y for _, y in team.bases), color="black", linewidth=0.8, zorder=0)


def task_label(config: Config, trial: int) -> str:
    """Which task trial `trial` ran: '' for the trajectory section's (tasks.kind fixed), else
    e.g. 'training task 7' or 'held-out task 2' (tasks.csv)."""
    if config.tasks.kind == "fixed":
        return ""
    from ..config.resolve import resolve

    plan = resolve(config).tasks
    phase = "held-out" if plan.phase(trial) == "held_out" else "training"
    return f"{phase} task {plan.numbers[trial - 1]}"
