"""Plotting helpers shared by the figures, the animations and the sweep figures: styles, a
figure on matplotlib's Agg canvas (pyplot's global state is never touched), saving as PNG and
SVG, the arms drawn at a pose, and the desired task sampled for plotting."""

from __future__ import annotations

import pathlib

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from . import kinematics
from .config import Config
from .parameters import BASE_POSITIONS

DESIRED = dict(color="black", linestyle="--", linewidth=1.4)
FIRST = dict(color="tab:red", linewidth=1.4)
LAST = dict(color="tab:blue", linewidth=1.4)
ARM_COLORS = ("tab:blue", "tab:orange")
COMMON_COLOR = "0.35"
LAMBDA_UNITS = ("N", "N", "N m")
SQRT_S = r"s$^{1/2}$"


def desired_task(config: Config, times=None) -> dict:
    """The desired task sampled at `times` (default: the trial at the publish period):
    times, q2 (2, n) rad, tip (2, n) m, lambda (3, n)."""
    from .diagram import make_reference
    s = config.simulation
    if times is None:
        count = int(round(s.trial_duration / s.publish_period))
        times = np.linspace(0.0, count * s.publish_period, count + 1)
    reference = make_reference(config)
    q2 = np.array([reference.motion(t)[0] for t in times]).T
    lam = np.array([reference.force(t) for t in times]).T
    tip = np.array([kinematics.tip_positions(kinematics.closed_chain_pose(q))[0]
                    for q in q2.T]).T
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


def draw_arms(ax, q, alpha=1.0, linestyle="-"):
    """Both arms at pose q: robot 1 and 2's own links, the common link (the two last links)
    as one grey bar, bases as triangles. Returns the line artists (robot 1, robot 2, common)."""
    arm1, arm2 = kinematics.joint_positions(q)
    kw = dict(alpha=alpha, linestyle=linestyle, solid_capstyle="round")
    marker = dict(marker="o", markersize=4)
    lines = [
        ax.plot(arm1[:3, 0], arm1[:3, 1], color=ARM_COLORS[0], linewidth=3, **marker, **kw)[0],
        ax.plot(arm2[:2, 0], arm2[:2, 1], color=ARM_COLORS[1], linewidth=3, **marker, **kw)[0],
        ax.plot([arm1[2, 0], arm2[1, 0]], [arm1[2, 1], arm2[1, 1]], color=COMMON_COLOR,
                linewidth=5, **kw)[0]]
    return lines


def draw_ground(ax):
    for x, _ in BASE_POSITIONS:
        ax.plot([x], [0.0], marker="^", markersize=11, color="black", zorder=5)
    ax.axhline(0.0, color="black", linewidth=0.8, zorder=0)
