"""An animated GIF of both arms and their common link over one logged trial.

`animate_trial(results_dir, trial)` writes results_dir/figures/arms_trial_NNNN.gif with
matplotlib's PillowWriter: the logged poses subsampled to `fps` frames per second of trial time
(played in real time), the desired tip path dashed and the tip's path so far in red.
"""

from __future__ import annotations

import pathlib

import numpy as np
from matplotlib.animation import PillowWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..experiment.results import Results
from .plotting import COMMON_COLOR, arm_color, desired_task, draw_ground


def animate_trial(
    results,
    trial: int,
    path=None,
    fps: float = 20.0,
    hold_s: float = 0.5,
    size_in=(3.6, 4.2),
    dpi: int = 80,
) -> pathlib.Path:
    """Writes the GIF of `trial` (its log must exist) and returns its path. `results` is a
    results directory or a mm_drake.experiment.results.Results."""
    if not isinstance(results, Results):
        results = Results(results)
    log = results.log(trial)
    if log is None:
        raise FileNotFoundError(f"{results.root}: no log of trial {trial} in logs/")
    path = (
        pathlib.Path(path)
        if path is not None
        else (results.figures_dir / f"arms_trial_{trial:04d}.gif")
    )
    path.parent.mkdir(parents=True, exist_ok=True)

    team = results.config.team()
    times, q = log["times"], log["state"][: team.sizes.joints]
    tips = log["tips"]
    lam = log["lambda"]
    dt = float(np.median(np.diff(times))) if len(times) > 1 else 1.0
    step = max(1, int(round(1.0 / (fps * dt))))
    frames = list(range(0, len(times), step))
    if frames[-1] != len(times) - 1:
        frames.append(len(times) - 1)
    frame_rate = 1.0 / (step * dt)
    frames += [frames[-1]] * int(round(hold_s * frame_rate))  # pause on the final pose
    desired = desired_task(results.config, times, trial)["tip"]

    drawings = [team.drawing(p) for p in q.T]
    points = np.vstack(
        [points for drawing in drawings[::step] for points, _ in drawing] + [np.array(team.bases)]
    )
    low, high = points.min(axis=0) - 0.25, points.max(axis=0) + 0.25

    fig = Figure(figsize=size_in, dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ax.set_aspect("equal")
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(min(low[1], -0.15), high[1])
    ax.grid(True, alpha=0.3)
    ax.set_xlabel("x (m)", fontsize=8)
    ax.set_ylabel("y (m)", fontsize=8)
    ax.tick_params(labelsize=7)
    draw_ground(ax, team)
    # legend entries for the artists drawn at each frame (over the static background)
    ax.plot([], [], color="black", linestyle="--", linewidth=1.0, label="desired tip path")
    ax.plot([], [], color="crimson", linewidth=1.4, label="tip path")
    for index, label in enumerate(team.arm_labels):
        ax.plot([], [], color=arm_color(index), linewidth=3, label=label.split(" (")[0])
    ax.plot([], [], color=COMMON_COLOR, linewidth=5, label=team.object_label)
    fig.legend(
        fontsize=6,
        loc="outside lower center",
        ncol=3,
        handlelength=1.5,
        columnspacing=1.0,
        frameon=False,
    )
    ax.set_title(
        f"trial {trial}: {len(team.arm_labels)} arms holding a {team.object_label}", fontsize=9
    )

    # Render the static part once, then show it as a raster behind the same axes: each frame
    # then draws only the moving arms, the trace and the clock (a few ms instead of ~50).
    fig.get_layout_engine().execute(fig)  # constrained layout settles in two passes
    fig.canvas.draw()
    fig.set_layout_engine("none")
    background = np.asarray(fig.canvas.buffer_rgba()).copy()
    for artist in [*ax.get_children(), *fig.legends, fig.patch]:
        artist.set_visible(False)
    ax.set_axis_off()
    fig.figimage(background, zorder=-1, origin="upper")

    (trace,) = ax.plot([], [], color="crimson", linewidth=1.4, zorder=4)
    (tip_marker,) = ax.plot([], [], "o", color="crimson", markersize=3.5, zorder=5)
    lines = [
        ax.plot([], [], color=COMMON_COLOR, linewidth=5, solid_capstyle="round")[0]
        if arm is None
        else ax.plot(
            [],
            [],
            color=arm_color(arm),
            linewidth=3,
            marker="o",
            markersize=3,
            solid_capstyle="round",
        )[0]
        for _, arm in drawings[0]
    ]
    ax.plot(*desired, color="black", linestyle="--", linewidth=1.0, zorder=3)
    text = ax.text(
        0.98, 0.98, "", transform=ax.transAxes, ha="right", va="top", fontsize=7, family="monospace"
    )

    writer = PillowWriter(fps=frame_rate)
    with writer.saving(fig, str(path), dpi=dpi):
        for index in frames:
            for line, (points, _) in zip(lines, drawings[index]):
                line.set_data(points[:, 0], points[:, 1])
            trace.set_data(tips[0, : index + 1], tips[1, : index + 1])
            tip_marker.set_data(tips[:, index : index + 1])
            text.set_text(
                f"t = {times[index]:4.2f} s\n"
                + "\n".join(
                    f"λ{k + 1} = {lam[k, index]:5.2f} {unit}"
                    for k, unit in enumerate(team.force_units()[:3])
                )
            )
            writer.grab_frame()
    return path
