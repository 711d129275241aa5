"""The figures and the animation drawn from small results directories (short trials)."""
import numpy as np
import pytest
from PIL import Image

from mm_drake import cli
from mm_drake.config import load_config
from mm_drake.figures import _weight_index, make_figures, network_spec, remove_stale_animations
from mm_drake.network import make_spec
from mm_drake.results import Results
from mm_drake.trials import run_experiment

STATIC = ["fig05_desired_tip_path", "fig06_desired_lambda1", "fig11_control_error",
          "fig12_tip_path", "fig13_lambda1", "fig14_lambda2", "fig15_lambda3", "summary_errors"]
WEIGHTS = ["fig07_R55_trials_05_06", "fig08_R55_trials_10_11", "fig09_W25_trials_05_06",
           "fig10_W25_trials_10_11"]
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
    run_experiment(load_config("working", ["trials=12", "keep_logs=[1, 5, 6, 10, 11]", SHORT]),
                   out)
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
    expected = {figures / f"{stem}{suffix}" for stem in STATIC + WEIGHTS
                for suffix in (".png", ".svg")} | set(gifs) | {  # Meshcat: every kept trial
        figures / f"trial_{trial:04d}.html" for trial in (1, 5, 6, 10, 11, 12)}
    assert set(paths) == expected
    assert sorted(figures.iterdir()) == sorted(expected)


def test_stale_animations_are_removed(tmp_path):
    names = ["arms_trial_0001.gif", "arms_trial_0012.gif", "arms_trial_0014.gif",
             "fig11_control_error.png", "notes.gif"]
    for name in names:
        (tmp_path / name).write_bytes(b"x")
    removed = remove_stale_animations(tmp_path, [1, 14])
    assert removed == [tmp_path / "arms_trial_0012.gif"]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(set(names) - {
        "arms_trial_0012.gif"})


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
    np.testing.assert_array_equal(results.log(6)["weights"][:, 0],
                                  np.load(out / "weights" / "trial_0005.npy"))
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
    assert _weight_index(one_hidden, "W") == \
        one_hidden.unpack(np.arange(one_hidden.size, dtype=float))[1][0][1, 4]
    assert _weight_index(make_spec([4, 4], 1.0, [15.0] * 5, biases=False), "R") is None


def test_too_few_trials_skip_the_weight_figures(tmp_path):
    run_experiment(load_config("working", ["trials=3", "keep_logs=[1, 2]", SHORT]), tmp_path)
    paths = make_figures(tmp_path, animate=False)
    figures = tmp_path / "figures"
    _check_images(figures, STATIC)
    assert not any(p.name.startswith(("fig07", "fig08", "fig09", "fig10")) for p in paths)
    assert not list(figures.glob("*.gif")) and not list(figures.glob("*.html"))
    assert Results(tmp_path).last_trial == 3   # the last trial is kept besides keep_logs


def test_no_compensator_through_the_cli(tmp_path, capsys):
    run_experiment(load_config("no-compensator", ["trials=2", SHORT]), tmp_path)
    assert cli.main(["figures", str(tmp_path), "--no-animation"]) == 0
    figures = tmp_path / "figures"
    _check_images(figures, STATIC)
    assert sorted(p.stem for p in figures.glob("*.png")) == sorted(STATIC)
    printed = capsys.readouterr().out.splitlines()
    assert len(printed) == 2 * len(STATIC) and all(line.startswith("wrote ") for line in printed)
