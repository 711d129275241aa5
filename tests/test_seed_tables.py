"""Seed aggregation of a sweep's summary (mm_drake.report.tables) and a variant's own grid in a
sweep
file (mm_drake.experiment.sweep), on synthetic summaries."""

import csv

import pytest

from mm_drake.config.schema import ConfigError
from mm_drake.experiment import seeds
from mm_drake.experiment.sweep import load_sweep
from mm_drake.report import tables

COLUMNS = [
    "task",
    "variant",
    "scenario",
    "status",
    "trials",
    "wall_time",
    "network.learning_rate",
    "network.seed",
    "mu_first",
    "mu_last",
    "mu_half_at",
    "position_error_first",
    "position_error_last",
    "position_error_half_at",
    "force_error_first",
    "force_error_last",
    "force_error_half_at",
    "mu_rises",
]


def summary_row(
    variant,
    seed,
    mu_last,
    rises,
    scenario="ideal",
    rate=1e-3,
    status="done",
    trials=250,
    position=0.3,
    force=0.3,
):
    return {
        "task": f"{variant}@{scenario}__seed={seed}",
        "variant": variant,
        "scenario": scenario,
        "status": status,
        "trials": trials,
        "wall_time": 1.0,
        "network.learning_rate": rate,
        "network.seed": seed,
        "mu_first": 10.0,
        "mu_last": mu_last,
        "mu_half_at": 3,
        "position_error_first": 1.0,
        "position_error_last": position,
        "position_error_half_at": 4,
        "force_error_first": 2.0,
        "force_error_last": 2.0 * force,
        "force_error_half_at": 5,
        "mu_rises": rises,
    }


def write_summary(folder, rows):
    folder.mkdir(parents=True, exist_ok=True)
    with (folder / "summary.csv").open("w", newline="") as handle:
        writer = csv.DictWriter(handle, COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    return folder


@pytest.fixture
def five_seeds(tmp_path):
    rows = [
        summary_row("robust", s, mu, rises)
        for s, (mu, rises) in enumerate([(3.0, 0), (2.0, 0), (1.0, 0), (3.0, 2), (5.0, 0)])
    ]
    rows += [summary_row("robust", s, 1.0, 0, rate=2e-3) for s in range(5)]
    rows += [
        summary_row("fragile", s, 1.0, 0, status="diverged at trial 4, t = 1.000 s", trials=3)
        for s in range(3)
    ]
    rows += [summary_row("fragile", s, 1.0, 0) for s in range(3, 5)]
    return write_summary(tmp_path / "out", rows)


def test_seed_aggregate_gives_median_range_and_counts(five_seeds):
    with (five_seeds / "summary.csv").open() as handle:
        aggregate = seeds.seed_aggregate(list(csv.DictReader(handle)))
    assert len(aggregate) == 3  # robust at two rates, fragile
    first = aggregate[0]
    assert (first["variant"], first["network.learning_rate"], first["seeds"]) == (
        "robust",
        "0.001",
        5,
    )
    # mu_last / mu_first over the seeds: 0.3, 0.2, 0.1, 0.3 (with 2 rises), 0.5
    assert first["mu_ratio_median"] == pytest.approx(0.3)
    assert (first["mu_ratio_min"], first["mu_ratio_max"]) == (
        pytest.approx(0.1),
        pytest.approx(0.5),
    )
    assert first["mu_rises_max"] == 2
    # the seed with 0.5 (> 0.35) and the one with rises miss: 3 of 5 meet
    assert first["meets"] == 3 and first["finished"] == 5
    fragile = aggregate[2]
    assert fragile["finished"] == 2 and fragile["meets"] == 2  # the two that finished
    assert "network.seed" not in first


def test_ambition_table_says_for_how_many_seeds(five_seeds):
    text = tables.ambition_table([five_seeds])
    lines = text.splitlines()
    assert len(lines) == 2 + 3
    robust = lines[2]
    assert "| robust@ideal | 0.001 | 5 | 0 [0, 2] | 0.300 [0.100, 0.500] | 0.300 |" in robust
    assert robust.endswith("| 4 of 5 | yes: 3 of 5 |")  # one seed at 0.5, one with rises
    assert lines[3].endswith("| 5 of 5 | yes: 5 of 5 |")
    assert lines[4].endswith("| 2 of 5 | no: 2 of 5 (3 stopped early) |")


def test_comparison_table_gives_median_and_range(five_seeds):
    text = tables.comparison_table([five_seeds])
    robust = text.splitlines()[2]
    assert "| ideal | robust, learning_rate=0.001 | 5 | 250 | 10 -> 3 [1, 5] |" in robust
    assert robust.endswith("| 5 of 5 done |")
    fragile = text.splitlines()[4]
    assert "| 3 [3, 250] |" in fragile  # finished trials: median 3 of (3, 3, 3, 250, 250)
    assert fragile.endswith("| 2 of 5 done; stopped at trial 4, 4, 4 |")


def test_one_seed_keeps_the_single_run_format(tmp_path):
    folder = write_summary(tmp_path / "one", [summary_row("working", 0, 2.0, 1)])
    line = tables.ambition_table([folder]).splitlines()[2]
    assert line == "| working@ideal | 0.001 | 1 | 1 | 0.200 | 0.300 | 0.300 | yes | no |"
    line = tables.comparison_table([folder]).splitlines()[2]
    assert "| 10 -> 2 (3) |" in line and line.endswith("| done |")


def test_sweep_writes_seeds_csv(five_seeds):
    seeds.write_seed_aggregate(five_seeds / "seeds.csv", five_seeds / "summary.csv")
    with (five_seeds / "seeds.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert [r["meets"] for r in rows] == ["3", "5", "2"]


def test_a_variant_grid_crosses_only_that_variant(tmp_path):
    spec = tmp_path / "s.yaml"
    spec.write_text(
        "trials: 1\nvariants:\n  - {name: none, config: no-compensator}\n"
        "  - {name: nn, config: working, grid: {network.seed: [0, 1, 2]}}\n"
        "scenarios:\n  - {name: ideal}\n  - {name: late, set: [trials=2]}\n"
        "grid:\n  network.learning_rate: [0.001]\n"
    )
    tasks, _ = load_sweep(spec)
    names = [t.name for t in tasks]
    assert names[:2] == ["none@ideal__learning_rate=0.001", "none@late__learning_rate=0.001"]
    assert len(names) == 2 + 2 * 3
    assert "nn@late__learning_rate=0.001__seed=2" in names
    bad = tmp_path / "bad.yaml"
    bad.write_text("variants:\n  - {name: nn, config: working, grid: {network.seed: 3}}\n")
    with pytest.raises(
        ConfigError,
        match=r"sweep.variants\[0\].grid.network.seed: must be a "
        r"non-empty list",
    ):
        load_sweep(bad)


def test_a_diverged_runs_reason_does_not_split_its_setting(tmp_path):
    """summary.csv's `reason` (why a run stopped; empty when done) is not a swept key: the
    seeds that stopped stay in their setting's row."""
    rows = [
        {
            **summary_row(
                "fragile", s, 1.0, 0, status="diverged at trial 4, t = 1.000 s", trials=3
            ),
            "reason": f"q2 out of reach (seed {s})",
        }
        for s in range(3)
    ] + [{**summary_row("fragile", s, 1.0, 0), "reason": ""} for s in range(3, 5)]
    folder = tmp_path / "out"
    folder.mkdir()
    with (folder / "summary.csv").open("w", newline="") as handle:
        writer = csv.DictWriter(handle, COLUMNS + ["reason"])
        writer.writeheader()
        writer.writerows(rows)
    (group,) = seeds.seed_aggregate(seeds.read_summary(folder))
    assert (group["seeds"], group["finished"]) == (5, 2)
    assert (
        tables.comparison_table([folder])
        .splitlines()[2]
        .endswith("| 2 of 5 done; stopped at trial 4, 4, 4 |")
    )


def test_every_column_the_sweep_writes_is_known_to_the_tables():
    """What mm_drake.experiment.sweep.summarise writes, but the swept keys, is in SUMMARY_COLUMNS
    (else
    a table would take it for a swept key and split the seeds)."""
    from mm_drake.experiment.sweep import Task, summarise

    task = Task("t", "v", "ideal", "working", (), (("network.seed", 0),))
    rows = [{"mu": 2.0, "position_error": 0.1, "force_error": 0.2}]
    for result in (
        {"task": task, "rows": rows, "wall_time": 1.0, "status": "done", "reason": ""},
        {"task": task, "rows": [], "wall_time": 1.0, "status": "failed: x", "reason": "x"},
    ):
        row = summarise(result)
        assert set(row) - {"network.seed"} == seeds.SUMMARY_COLUMNS


@pytest.mark.parametrize(
    "damage, words",
    [
        (
            lambda r: {k: v for k, v in r.items() if k != "force_error_last"},
            "line 1: no column 'force_error_last'; summary.csv has the columns",
        ),
        (
            lambda r: {**r, "mu_first": "abc"},
            "line 2: mu_first: must be a number (nan where the run has none), got 'abc'",
        ),
        (
            lambda r: {**r, "trials": "2.5"},
            "line 2: trials: must be a whole number >= 0, got '2.5'",
        ),
        (
            lambda r: {**r, "mu_half_at": "-1"},
            "line 2: mu_half_at: must be a whole number >= 0 or empty, got '-1'",
        ),
        (lambda r: {**r, "status": ""}, "line 2: status: must be done, diverged at ..."),
    ],
)
def test_a_damaged_summary_is_one_line_naming_the_line_and_column(tmp_path, damage, words, capsys):
    from mm_drake import cli

    row = damage(summary_row("working", 0, 2.0, 1))
    folder = tmp_path / "out"
    folder.mkdir()
    with (folder / "summary.csv").open("w", newline="") as handle:
        writer = csv.DictWriter(handle, list(row))
        writer.writeheader()
        writer.writerow(row)
    for kind in ("comparison", "ambition"):
        assert cli.main(["table", kind, str(folder)]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and words in err, err
        assert str(folder / "summary.csv") in err


def test_a_summary_cut_short_names_its_line(tmp_path, capsys):
    from mm_drake import cli

    folder = write_summary(tmp_path / "out", [summary_row("working", s, 2.0, 1) for s in (0, 1)])
    text = (folder / "summary.csv").read_text()
    (folder / "summary.csv").write_text(text[: text.rindex("\n", 0, len(text) - 1) + 20])
    assert cli.main(["table", "comparison", str(folder)]) == 2
    err = capsys.readouterr().err
    assert "line 3:" in err and "missing (the line is cut short)" in err, err


def test_a_variant_may_name_its_own_scenario(tmp_path):
    """`scenario: NAME` in a variant: that named scenario's overrides for its tasks alone,
    named NAME@SCENARIO with the scenario in summary.csv's column."""
    from mm_drake.config import load_config
    from mm_drake.config.scenarios import scenario_overrides

    path = tmp_path / "sweep.yaml"
    path.write_text(
        "trials: 2\nvariants:\n"
        "  - {name: worn, config: robust, scenario: wear, set: ['network.dead_zone=4']}\n"
        "  - {name: plain, config: working}\n"
    )
    tasks, _ = load_sweep(path)
    assert [(t.name, t.variant, t.scenario) for t in tasks] == [
        ("worn@wear", "worn", "wear"),
        ("plain", "plain", ""),
    ]
    expected = load_config(
        "robust", ["trials=2", "network.dead_zone=4"] + scenario_overrides("wear")
    )
    assert load_config(tasks[0].config, tasks[0].overrides) == expected
    assert load_config(tasks[1].config, tasks[1].overrides).scenario.friction_growth == 0


@pytest.mark.parametrize(
    "text, words",
    [
        (
            "variants: [{config: robust, scenario: dust}]\n",
            "sweep.variants[0].scenario: unknown name 'dust'; named scenarios are ideal, noise",
        ),
        (
            "variants: [{config: robust, scenario: wear}]\nscenarios: [noise]\n",
            "sweep.variants[0].scenario: 'wear' cannot be crossed with sweep.scenarios",
        ),
    ],
)
def test_a_variants_scenario_is_checked(tmp_path, text, words):
    path = tmp_path / "sweep.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=words.replace("[", r"\[").replace("]", r"\]")):
        load_sweep(path)
