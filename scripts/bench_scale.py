"""--scale and --sweep: cost against the joint count and the network's width, and a sweep with 1
and 2 workers (scripts/benchmark.py runs it; prints figures, asserts nothing)."""

from __future__ import annotations

import math
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np
from bench_end_to_end import _timed_subprocess
from bench_trial import diagram_cost, trial_times

from mm_drake.config import load_config
from mm_drake.studies.run import TrialRunner
from mm_drake.systems.compensator import NeuralCompensator

# ---------------------------------------------------------------- --scale


def _chain_angles(links: int) -> list[float]:
    """A bent start pose whose joint angles sum to 90 deg (the tip points up)."""
    angles = [60.0] + [35.0 * (-1) ** j for j in range(links - 1)]
    angles[-1] += 90.0 - sum(angles)
    return angles


def _tip(base, angles, length):
    x, y, theta = base[0], base[1], 0.0
    for angle in angles:
        theta += math.radians(angle)
        x, y = x + length * math.cos(theta), y + length * math.sin(theta)
    return x, y


def planar_pair(links_left: int, links_right: int) -> dict:
    """A planar description of two arms (links_left + links_right joints, each arm 1.2 m long)
    holding a 0.6 m bar at right angles, closed at its start pose; the first n - 3 joints are
    independent."""
    half = 0.3
    arms = []
    left_base = [-0.6, 0.0]
    for name, links, base in (("left", links_left, left_base), ("right", links_right, None)):
        angles, length = _chain_angles(links), 1.2 / links
        if base is None:  # its tip at the bar's right end: 2 * half right of the left tip
            tip = _tip(left_base, _chain_angles(links_left), 1.2 / links_left)
            reach = _tip([0.0, 0.0], angles, length)
            base = [tip[0] + 2 * half - reach[0], tip[1] - reach[1]]
        link = {"length": length, "mass": 2.0 / links, "com": [length / 2, 0.0]}
        arms.append(
            {
                "name": name,
                "base": base,
                "start_deg": angles,
                "links": [{**link, "inertia": link["mass"] * length**2 / 12}] * links,
            }
        )
    n = links_left + links_right
    joints = [f"left.{j}" for j in range(links_left)] + [f"right.{j}" for j in range(links_right)]
    return {
        "name": f"pair-{links_left}+{links_right}",
        "arms": arms,
        "object": {
            "mass": 0.5,
            "inertia": 0.015,
            "grasps": [
                {"arm": "left", "position": [-half, 0.0], "angle_deg": 90.0},
                {"arm": "right", "position": [half, 0.0], "angle_deg": 90.0},
            ],
        },
        "independent": joints[: n - 3],
    }


def _pair_config(description: dict, path: pathlib.Path) -> pathlib.Path:
    """A config for the description (saved beside it): three-arms' settings sized to it, the
    first two independent joints moving by 5 and -5 deg in the trial."""
    import yaml

    team = path.with_suffix(".team.yaml")
    team.write_text(yaml.safe_dump(description))
    start = [a for arm in description["arms"] for a in arm["start_deg"]]
    k, n = len(description["independent"]), len(start)
    config = {
        "base": "three-arms",
        "system": str(team),
        "gains": {"kp": [50.0] * k, "kv": [15.0] * k, "kf": [10.0] * 3},
        "trajectory": {
            "q2_initial_deg": start[:k],
            "q2_final_deg": [a + (5.0, -5.0)[j] if j < 2 else a for j, a in enumerate(start[:k])],
            "lambda_initial": [0.0] * 3,
            "lambda_final": [5.0, 0.0, 0.0],
        },
        "network": {"output_scale": [5.0] * n},
    }
    path.write_text(yaml.safe_dump(config))
    return path


def _trial_cost(config, trials: int, repetitions: int) -> tuple:
    """(joints n, constraints m, independent k, weights, µs per derivative evaluation, median
    s per trial) after a warm-up trial."""
    runner = TrialRunner(config)
    runner.run_trial(1)
    cost = diagram_cost(runner, repetitions)
    walls = trial_times(runner, trials)[0]
    sizes = runner.team.sizes
    weights = runner.weights().size if isinstance(runner.compensator, NeuralCompensator) else 0
    return sizes.joints, sizes.constraints, sizes.independent, weights, cost, np.median(walls)


def _scale_row(label, figures) -> str:
    n, m, k, weights, cost, per_trial = figures
    return (
        f"    {label:<28} n {n:2d}, m {m:2d}, k {k:2d}, {weights:5d} weights: "
        f"{cost:6.1f} µs per derivative evaluation, {per_trial:.3f} s per trial"
    )


def _sweep_speedup(trials: int, tmp: pathlib.Path) -> None:
    sweep = tmp / "sweep.yaml"
    sweep.write_text(
        f"trials: {trials}\n"
        "variants:\n  - {name: working, config: working}\n"
        "grid:\n  network.learning_rate: [0.002, 0.004, 0.008, 0.016]\n"
    )
    command = pathlib.Path(sys.executable).with_name("mm-drake")
    print(f"--- sweeps: 4 tasks of {trials} trials of working (a grid of learning rates)")
    walls = {}
    for workers in (1, 2):
        wall, cpu, _ = _timed_subprocess(
            [command, "sweep", sweep, "--out", tmp / f"w{workers}", "--workers", str(workers)]
        )
        walls[workers] = wall
        print(
            f"    mm-drake sweep FILE --out DIR --workers {workers}: {wall:.1f} s wall "
            f"({cpu:.1f} s CPU of its processes); load average {os.getloadavg()[0]:.2f}"
        )
    print(f"    speed-up from 1 to 2 workers: {walls[1] / walls[2]:.2f}")
    wall = _scheduler_sweep(command, sweep, tmp / "cluster", workers=2)
    print(
        f"    mm-drake sweep FILE --out DIR --scheduler tcp://127.0.0.1:PORT (a Dask scheduler "
        f"and 2 single-threaded worker processes started before, on this machine): {wall:.1f} "
        f"s wall; against --workers 1: {walls[1] / wall:.2f}, against --workers 2: "
        f"{walls[2] / wall:.2f}"
    )


def _free_port() -> int:
    import socket

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _scheduler_sweep(command, sweep: pathlib.Path, out: pathlib.Path, workers: int) -> float:
    """Wall s of `mm-drake sweep --scheduler` on a Dask cluster started beforehand (`dask
    scheduler`, `dask worker --nworkers N --nthreads 1`, as on a cluster's nodes; their start
    is not timed: the sweep waits for the workers as it would for a cluster's)."""
    dask = pathlib.Path(sys.executable).with_name("dask")
    address = f"tcp://127.0.0.1:{_free_port()}"
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    port = address.rsplit(":", 1)[1]
    processes = [
        subprocess.Popen(
            [dask, "scheduler", "--host", "127.0.0.1", "--port", port, "--no-dashboard"], **quiet
        )
    ]
    try:
        time.sleep(3.0)
        processes.append(
            subprocess.Popen(
                [
                    dask,
                    "worker",
                    address,
                    "--nworkers",
                    str(workers),
                    "--nthreads",
                    "1",
                    "--no-dashboard",
                ],
                **quiet,
            )  # fmt: skip
        )
        time.sleep(8.0)  # the workers start and import nothing of the sweep's yet
        wall, _, _ = _timed_subprocess(
            [command, "sweep", sweep, "--out", out, "--scheduler", address]
        )
        return wall
    finally:
        for process in reversed(processes):
            process.terminate()
            process.wait(timeout=30)


SCALE_PAIRS = ((2, 2), (3, 2), (5, 4), (6, 6), (7, 7))
SCALE_WIDTHS = (10, 20, 50, 100, 200)


def scale(overrides, trials: int, repetitions: int, sweep: bool = True) -> None:
    """Cost of one trial against the joint count (generated two-arm planar teams, the spatial
    pair) and against the network's width (working), then a small sweep with 1 and 2 workers."""
    print(
        f"--- scale: median of {trials} trials after a warm-up trial; load average "
        f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores"
    )
    with tempfile.TemporaryDirectory(prefix="mm_drake_scale_") as tmp:
        tmp = pathlib.Path(tmp)
        print("    joints (planar pairs from generated descriptions; the spatial pair):")
        for left, right in SCALE_PAIRS:
            path = _pair_config(planar_pair(left, right), tmp / f"pair-{left}-{right}.yaml")
            config = load_config(str(path), overrides)
            print(
                _scale_row(f"planar pair {left}+{right}", _trial_cost(config, trials, repetitions))
            )
        for name in ("working", "three-arms", "spatial-pair"):
            config = load_config(name, overrides)
            print(_scale_row(name, _trial_cost(config, trials, repetitions)))
        print("    width (working, network.hidden_sizes=[w, w]):")
        for width in SCALE_WIDTHS:
            config = load_config(
                "working", [*overrides, f"network.hidden_sizes=[{width}, {width}]"]
            )
            print(_scale_row(f"w = {width}", _trial_cost(config, trials, repetitions)))
        if sweep:
            _sweep_speedup(trials, tmp)
