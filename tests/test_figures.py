"""The figures and the animation drawn from small results directories (short trials): the
files, and what is plotted (a spy on matplotlib's Axes.plot) against trials.csv and the logs
read back independently."""

import csv

import matplotlib.axes
import numpy as np
import pytest
from PIL import Image

from mm_drake import cli
from mm_drake.chain.network import make_spec
from mm_drake.config import load_config
from mm_drake.core.metrics import NOISE
from mm_drake.experiment.results import Results
from mm_drake.report import figures
from mm_drake.report.figures import (
    _weight_index,
    make_figures,
    network_spec,
    remove_stale_animations,
)
from mm_drake.studies.run import run_experiment

STATIC = [
    "fig05_desired_tip_path",
    "fig06_desired_lambda1",
    "fig11_control_error",
    "fig12_tip_path",
    "fig13_lambda1",
    "fig14_lambda2",
    "fig15_lambda3",
    "summary_errors",
]
WEIGHTS = [
    "fig07_R55_trials_05_06",
    "fig08_R55_trials_10_11",
    "fig09_W25_trials_05_06",
    "fig10_W25_trials_10_11",
]
SHORT = "simulation.trial_duration=0.5"


def _check_images(directory, stems):
    for stem in stems:
        png, svg = directory / f"{stem}.png", directory / f"{stem}.svg"
        assert png.exists() and png.stat().st_size > 10_000, png
        assert svg.exists() and svg.stat().st_size > 5_000, svg
        with Image.open(png) as image:
            assert min(image.size) > 300


def _frames(path) -> int:
    with Image.open(path) as image:
        return image.n_frames


@pytest.fixture(scope="module")
def learning_run(tmp_path_factory):
    """12 half-second trials with a compensator, logs of 1, 5, 6, 10, 11 and the last (12)."""
    out = tmp_path_factory.mktemp("learning")
    run_experiment(load_config("working", ["trials=12", "keep_logs=[1, 5, 6, 10, 11]", SHORT]), out)
    return out, make_figures(out, animate=True)


def test_every_figure_and_both_animations(learning_run):
    out, paths = learning_run
    figures = out / "figures"
    _check_images(figures, STATIC + WEIGHTS)
    gifs = [figures / "arms_trial_0001.gif", figures / "arms_trial_0012.gif"]
    for gif in gifs:
        assert gif.exists() and _frames(gif) > 1
    # 0.5 s at 20 frames per second, the first and the last sample
    assert _frames(gifs[0]) >= 10
    expected = (
        {figures / f"{stem}{suffix}" for stem in STATIC + WEIGHTS for suffix in (".png", ".svg")}
        | set(gifs)
        | {  # Meshcat: every kept trial
            figures / f"trial_{trial:04d}.html" for trial in (1, 5, 6, 10, 11, 12)
        }
    )
    assert set(paths) == expected
    assert sorted(figures.iterdir()) == sorted(expected)


def test_stale_animations_are_removed(tmp_path):
    names = [
        "arms_trial_0001.gif",
        "arms_trial_0012.gif",
        "arms_trial_0014.gif",
        "fig11_control_error.png",
        "notes.gif",
    ]
    for name in names:
        (tmp_path / name).write_bytes(b"x")
    removed = remove_stale_animations(tmp_path, [1, 14])
    assert removed == [tmp_path / "arms_trial_0012.gif"]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        set(names) - {"arms_trial_0012.gif"}
    )


def test_first_and_last_trial_are_the_logged_ones(learning_run):
    out, _ = learning_run
    results = Results(out)
    assert results.logged_trials == [1, 5, 6, 10, 11, 12]
    assert (results.first_trial, results.last_trial) == (1, 12)


def test_weight_difference_is_the_footnotes(learning_run):
    """Delta R(xi) = [R(6, xi) - R(6, 0)] - [R(5, xi) - R(5, 0)], read back from the logs."""
    out, _ = learning_run
    results = Results(out)
    spec = network_spec(results.config)
    index = _weight_index(spec, "R")
    r5, r6 = (results.log(t)["weights"][index] for t in (5, 6))
    theta6 = results.log(6)["weights"][:, -1]
    assert r6[-1] == spec.weight(theta6, 1, 5, 5)
    # the weight at the start of trial 6 is the one trial 5 ended with
    np.testing.assert_array_equal(
        results.log(6)["weights"][:, 0], np.load(out / "weights" / "trial_0005.npy")
    )
    difference = (r6 - r6[0]) - (r5 - r5[0])
    assert difference[0] == 0.0 and np.abs(difference).max() > 0


def test_weight_index_matches_unpack():
    spec = make_spec([20, 20], 1.0, [15.0] * 5, biases=True)
    theta = np.arange(spec.size, dtype=float)
    _, (R, _), (W, _) = spec.unpack(theta)
    assert _weight_index(spec, "R") == R[4, 4]
    assert _weight_index(spec, "W") == W[1, 4]
    one_hidden = make_spec([20], 1.0, [15.0] * 5, biases=False)
    assert _weight_index(one_hidden, "R") is None
    assert (
        _weight_index(one_hidden, "W")
        == one_hidden.unpack(np.arange(one_hidden.size, dtype=float))[1][0][1, 4]
    )
    assert _weight_index(make_spec([4, 4], 1.0, [15.0] * 5, biases=False), "R") is None


def test_too_few_trials_skip_the_weight_figures(tmp_path):
    run_experiment(load_config("working", ["trials=3", "keep_logs=[1, 2]", SHORT]), tmp_path)
    paths = make_figures(tmp_path, animate=False)
    figures = tmp_path / "figures"
    _check_images(figures, STATIC)
    assert not any(p.name.startswith(("fig07", "fig08", "fig09", "fig10")) for p in paths)
    assert not list(figures.glob("*.gif")) and not list(figures.glob("*.html"))
    assert Results(tmp_path).last_trial == 3  # the last trial is kept besides keep_logs


def test_no_compensator_through_the_cli(tmp_path, capsys):
    run_experiment(load_config("no-compensator", ["trials=2", SHORT]), tmp_path)
    assert cli.main(["figures", str(tmp_path), "--no-animation"]) == 0
    figures = tmp_path / "figures"
    _check_images(figures, STATIC)
    assert sorted(p.stem for p in figures.glob("*.png")) == sorted(STATIC)
    printed = capsys.readouterr().out.splitlines()
    assert len(printed) == 2 * len(STATIC) and all(line.startswith("wrote ") for line in printed)


# ---------------------------------------------------------------- what is plotted


@pytest.fixture
def plotted(monkeypatch):
    """Every Axes.plot call, (axes, x, y, kwargs), with the figures drawn but not saved."""
    calls = []
    real = matplotlib.axes.Axes.plot

    def spy(self, *args, **kwargs):
        data = [np.asarray(a, dtype=float) for a in args if not isinstance(a, str)]
        calls.append((self, *(data + [None, None])[:2], kwargs))
        return real(self, *args, **kwargs)

    monkeypatch.setattr(matplotlib.axes.Axes, "plot", spy)
    monkeypatch.setattr(figures, "save_figure", lambda fig, *args: [])
    return calls


def csv_columns(path) -> dict:
    """trials.csv by the csv module alone: column -> array."""
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    return {key: np.array([float(row[key]) for row in rows]) for key in rows[0]}


def _with_mu(source, target, mu) -> None:
    """A copy of a results directory's config and trials.csv with the mu column replaced."""
    target.mkdir()
    (target / "config.yaml").write_bytes((source / "config.yaml").read_bytes())
    with open(source / "trials.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    with open(target / "trials.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, list(rows[0]))
        writer.writeheader()
        writer.writerows({**row, "mu": repr(float(value))} for row, value in zip(rows, mu))


@pytest.mark.parametrize("mu", [None, "rising"])
def test_fig11_plots_mu_of_trials_csv_and_marks_its_rises(learning_run, plotted, tmp_path, mu):
    """The run's own mu (falling at every step: no marks), and the same directory with mu
    rising at 5 of its 11 steps (one above NOISE each; one more below NOISE, not marked)."""
    out, _ = learning_run
    if mu:
        values = csv_columns(out / "trials.csv")["mu"].copy()
        for step in (2, 3, 6, 9, 11):
            values[step] = values[step - 1] * 1.01
        values[7] = values[6] * (1 + 0.1 * NOISE)  # a rise within the noise
        _with_mu(out, tmp_path / "rising", values)
        out = tmp_path / "rising"
    data = csv_columns(out / "trials.csv")
    figures.fig11_control_error(Results(out))
    (_, x, y, _), *markers = plotted
    np.testing.assert_array_equal(x, data["trial"])
    np.testing.assert_array_equal(y, data["mu"])
    mu = data["mu"]
    rises = [i for i in range(1, len(mu)) if mu[i] - mu[i - 1] > NOISE * mu[i - 1]]
    if not rises:
        assert markers == []
        return
    assert rises == [2, 3, 6, 9, 11]
    ((_, x, y, _),) = markers
    np.testing.assert_array_equal(x, data["trial"][rises])
    np.testing.assert_array_equal(y, mu[rises])


def test_summary_errors_plots_every_error_column(learning_run, plotted):
    out, _ = learning_run
    data = csv_columns(out / "trials.csv")
    figures.summary_errors(Results(out))
    want = [  # (panel, column, divided by)
        (0, "position_error", 1.0),
        (0, "position_error_q21", 1.0),
        (0, "position_error_q22", 1.0),
        (1, "force_error", 1.0),
        (1, "force_error_lambda1", 1.0),
        (1, "force_error_lambda2", 1.0),
        (1, "force_error_lambda3", 1.0),
        (2, "mu", data["mu"][0]),
        (2, "position_error", data["position_error"][0]),
        (2, "force_error", data["force_error"][0]),
    ]
    assert len(plotted) == len(want)
    panels = list(dict.fromkeys(ax for ax, *_ in plotted))
    assert len(panels) == 3
    for (ax, x, y, _), (panel, column, scale) in zip(plotted, want):
        assert ax is panels[panel], column
        np.testing.assert_array_equal(x, data["trial"])
        np.testing.assert_array_equal(y, data[column] / scale, err_msg=column)


@pytest.mark.parametrize("component", [0, 1, 2])
def test_lambda_figures_plot_the_logged_forces(learning_run, plotted, component):
    out, _ = learning_run
    logs = {trial: np.load(out / "logs" / f"trial_{trial:04d}.npz") for trial in (1, 12)}
    figures.fig_lambda(Results(out), component)
    (_, x, y, _), *trials = plotted
    np.testing.assert_array_equal(x, logs[1]["times"])
    np.testing.assert_array_equal(y, logs[1]["lambda_desired"][component])
    assert len(trials) == 2
    for (_, x, y, _), trial in zip(trials, (1, 12)):
        np.testing.assert_array_equal(x, logs[trial]["times"])
        np.testing.assert_array_equal(y, logs[trial]["lambda"][component])


def test_tip_path_figure_plots_the_logged_tips(learning_run, plotted):
    out, _ = learning_run
    logs = {trial: np.load(out / "logs" / f"trial_{trial:04d}.npz") for trial in (1, 12)}
    figures.fig12_tip_path(Results(out))
    paths = [
        (x, y)
        for _, x, y, kwargs in plotted
        if kwargs.get("label", "").startswith("trial ")
        and x is not None
        and x.size > 1
        and not np.array_equal(x, logs[1]["times"])
    ]
    assert len(paths) == 2
    for (x, y), trial in zip(paths, (1, 12)):
        np.testing.assert_array_equal(x, logs[trial]["tips"][0])
        np.testing.assert_array_equal(y, logs[trial]["tips"][1])
