import csv

from mm_drake.sweep import load_sweep, run_sweep, trials_to_half


def test_two_task_sweep_on_a_local_cluster(tmp_path):
    spec = tmp_path / "sweep.yaml"
    spec.write_text("trials: 2\nvariants:\n  - {name: none, config: no-compensator}\n"
                    "  - {name: ilc, config: ilc}\n")
    summary = run_sweep(spec, tmp_path / "out", workers=2, progress=None)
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
    spec.write_text("trials: 1\nvariants:\n  - {name: nn, config: working}\n"
                    "grid:\n  network.seed: [0, 1]\n"
                    "random:\n  n: 2\n  seed: 3\n  ranges:\n"
                    "    network.learning_rate: {low: 1.0e-5, high: 1.0e-3, log: true}\n")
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
