import csv

from mm_drake.core.metrics import trials_to_half
from mm_drake.experiment.sweep import Task, load_sweep, run_sweep
from mm_drake.report import sweep_figures


def test_two_task_sweep_on_a_local_cluster(tmp_path):
    spec = tmp_path / "sweep.yaml"
    spec.write_text(
        "trials: 2\nvariants:\n  - {name: none, config: no-compensator}\n"
        "  - {name: ilc, config: ilc}\n"
    )
    results, summary = run_sweep(spec, tmp_path / "out", workers=2, progress=None)
    sweep_figures.sweep_figures(tmp_path / "out", results, summary)
    assert [s["task"] for s in summary] == ["none", "ilc"]
    with open(tmp_path / "out" / "summary.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert [r["task"] for r in rows] == ["none", "ilc"]
    assert float(rows[1]["mu_last"]) < float(rows[1]["mu_first"])
    with open(tmp_path / "out" / "sweep.csv") as handle:
        assert len(list(csv.DictReader(handle))) == 4
    assert (tmp_path / "out" / "figures" / "sweep_errors_by_trial.png").stat().st_size > 5000


def test_grid_and_random_draws_expand(tmp_path):
    spec = tmp_path / "s.yaml"
    spec.write_text(
        "trials: 1\nvariants:\n  - {name: nn, config: working}\n"
        "grid:\n  network.seed: [0, 1]\n"
        "random:\n  n: 2\n  seed: 3\n  ranges:\n"
        "    network.learning_rate: {low: 1.0e-5, high: 1.0e-3, log: true}\n"
    )
    tasks, _ = load_sweep(spec)
    assert len(tasks) == 4
    assert all(1e-5 <= dict(t.swept)["network.learning_rate"] <= 1e-3 for t in tasks)


def test_trials_to_half():
    assert trials_to_half([4.0, 3.0, 2.0, 1.0]) == 3
    assert trials_to_half([4.0, 3.0]) is None


def test_sweep_command_line(tmp_path, capsys):
    from mm_drake import cli

    spec = tmp_path / "one.yaml"
    spec.write_text("trials: 1\nvariants:\n  - {name: none, config: no-compensator}\n")
    assert cli.main(["sweep", str(spec), "--out", str(tmp_path / "o"), "--workers", "1"]) == 0
    assert (tmp_path / "o" / "summary.csv").exists()
    bad = tmp_path / "bad.yaml"
    bad.write_text("variants:\n  - {name: x, config: working, set: ['network.learning_rate=-1']}\n")
    assert cli.main(["sweep", str(bad), "--out", str(tmp_path / "b")]) == cli.EXIT_BAD_INPUT
    assert "network.learning_rate" in capsys.readouterr().err


def test_final_error_figure_draws_one_line_per_variant_and_scenario(tmp_path, monkeypatch):
    results, summary = [], []
    for scenario, base in (("ideal", 1.0), ("noise", 10.0)):
        for rate in (1e-4, 1e-3):
            task = Task(
                f"net@{scenario}",
                "net",
                scenario,
                "working",
                (),
                (("network.learning_rate", rate),),
            )
            results.append(
                {
                    "task": task,
                    "rows": [{"trial": 1, "mu": base, "position_error": base, "force_error": base}],
                }
            )
            summary.append(
                {
                    "variant": "net",
                    "scenario": scenario,
                    "network.learning_rate": rate,
                    "mu_last": base * (2 if rate > 5e-4 else 1),
                    "position_error_last": base,
                    "force_error_last": base,
                }
            )
    lines = {}
    save = sweep_figures.save_figure

    def spy(fig, folder, stem):
        lines[stem] = {line.get_label(): list(line.get_ydata()) for line in fig.axes[0].lines}
        return save(fig, folder, stem)

    monkeypatch.setattr(sweep_figures, "save_figure", spy)
    sweep_figures.sweep_figures(tmp_path, results, summary)
    assert lines["sweep_final_vs_network_learning_rate"] == {
        "net@ideal": [1.0, 2.0],
        "net@noise": [10.0, 20.0],
    }
