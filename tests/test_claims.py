"""mm_drake.report.claims on synthetic results directories whose answers are known by construction:
each verdict both ways (and 'partly' / 'n/a' where they exist), thresholds from the config."""

from __future__ import annotations

import csv
import dataclasses as dc
import math

import numpy as np
import pytest

from mm_drake.config.schema import Config
from mm_drake.experiment.results import CSV_COLUMNS, ResultsDirectory
from mm_drake.report import claims

CLAIMS = ("Theorem 1", "Corollary 3", "Proposition 1", "Theorem 2", "Conjecture")


def paper_config(**sections) -> Config:
    """The default (paper's) config; sections maps a section name to its changed fields."""
    config = Config()
    for name, fields in sections.items():
        config = dc.replace(config, **{name: dc.replace(getattr(config, name), **fields)})
    return config


def write_run(
    root,
    mu,
    config: Config | None = None,
    trials_asked: int | None = None,
    logs: dict | None = None,
    **columns,
):
    """A results directory: config.yaml (Config.to_yaml, trials = trials_asked or len(mu)),
    trials.csv with one row per entry of mu (columns: lists that replace the defaults below),
    and logs/trial_NNNN.npz with a `weights` array (n_weights, n_samples) for each entry of
    logs. Returns the directory."""
    root.mkdir(parents=True, exist_ok=True)
    n = len(mu)
    config = dc.replace(config or paper_config(), trials=trials_asked or n)
    ResultsDirectory(root).save_config(config)  # config.yaml as a run writes it
    p = np.arange(1, n + 1, dtype=float)
    values = {
        "mu": list(mu),
        "position_error": list(0.04 / p),
        "force_error": list(1.0 / p),
        "position_error_q21": list(0.02 / p),
        "position_error_q22": list(0.03 / p),
        "force_error_lambda1": list(0.9 / p),
        "force_error_lambda2": list(0.3 / p),
        "force_error_lambda3": list(0.1 / p),
        "peak_position_error_deg": [2.0] * n,
        "peak_force_error": [0.5] * n,
        "weight_norm": [1.0] * n,
        "max_weight_change": [1e-9] * n,
        "peak_residual": [1e-8] * n,
        "wall_time": [0.1] * n,
    }
    for name, column in columns.items():
        assert name in values and len(column) == n, name
        values[name] = list(column)
    with (root / "trials.csv").open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(CSV_COLUMNS)
        for index in range(n):
            writer.writerow(
                [index + 1 if c == "trial" else repr(float(values[c][index])) for c in CSV_COLUMNS]
            )
    for trial, weights in (logs or {}).items():
        path = ResultsDirectory(root).log_path(trial)
        path.parent.mkdir(exist_ok=True)
        np.savez(path, weights=weights, times=np.linspace(0, 2, weights.shape[1]))
    return root


def verdict(root, claim: str) -> str:
    rows = {name.split(":")[0]: v for name, _, v in claims.verdicts(claims.evaluate(root))}
    return rows[claim]


def measured(root, claim: str) -> str:
    rows = {name.split(":")[0]: text for name, text, _ in claims.verdicts(claims.evaluate(root))}
    return rows[claim]


MU = [3.0, 2.5, 2.0, 1.8, 1.7, 1.6]


# ---------------------------------------------------------------- Theorem 1


def test_theorem_1_holds_within_the_residual_bound(tmp_path):
    assert verdict(write_run(tmp_path, MU, peak_residual=[9e-6] * 6), "Theorem 1") == "holds"


def test_theorem_1_fails_over_the_residual_bound(tmp_path):
    residual = [1e-8, 1e-8, 2e-5, 1e-8, 1e-8, 1e-8]
    assert verdict(write_run(tmp_path, MU, peak_residual=residual), "Theorem 1") == "fails"


def test_theorem_1_reads_the_bound_from_the_config(tmp_path):
    """simulation.residual_bound 1e-4: 2e-5 is within it (the default bound is 1e-5)."""
    config = paper_config(simulation={"residual_bound": 1e-4})
    root = write_run(tmp_path / "loose", MU, config=config, peak_residual=[2e-5] * 6)
    assert verdict(root, "Theorem 1") == "holds"
    assert "of at most 0.0001" in measured(root, "Theorem 1")
    config = paper_config(simulation={"residual_bound": 1e-6})
    root = write_run(tmp_path / "tight", MU, config=config, peak_residual=[2e-6] * 6)
    assert verdict(root, "Theorem 1") == "fails"


def test_theorem_1_fails_when_trials_are_missing(tmp_path):
    root = write_run(tmp_path, MU, trials_asked=10)
    assert verdict(root, "Theorem 1") == "fails"
    assert measured(root, "Theorem 1").startswith("6/10 trials")


def test_theorem_1_fails_on_a_non_finite_peak(tmp_path):
    peak = [2.0, 2.0, math.nan, 2.0, 2.0, 2.0]
    assert verdict(write_run(tmp_path, MU, peak_force_error=peak), "Theorem 1") == "fails"


# ---------------------------------------------------------------- Corollary 3


def test_weight_change_bound_is_appendix_d():
    """lambda_n * largest output scale * max(hidden scale, 1) * sqrt(T) * mu."""
    config = paper_config()  # 5e-5, output scales up to 30, hidden 1, T = 2 s
    assert claims.weight_change_bound(config, 2.0) == pytest.approx(5e-5 * 30 * math.sqrt(2) * 2)
    config = paper_config(
        network={"hidden_scale": 2.0, "learning_rate": 1e-3}, simulation={"trial_duration": 0.5}
    )
    assert claims.weight_change_bound(config, 3.0) == pytest.approx(1e-3 * 30 * 2 * 0.5**0.5 * 3)
    config = paper_config(network={"hidden_scale": 0.5})
    assert claims.weight_change_bound(config, 1.0) == pytest.approx(5e-5 * 30 * math.sqrt(2))


# bounds of the paper config for mu = (2, 1): 4.243e-3 and 2.121e-3
MU_2 = [2.0, 1.0]


def test_corollary_3_holds_within_each_trials_bound(tmp_path):
    root = write_run(tmp_path, MU_2, max_weight_change=[4.0e-3, 2.0e-3])
    assert verdict(root, "Corollary 3") == "holds"
    assert claims.evaluate(root)["weight_change_over_bound"] == pytest.approx(
        2.0e-3 / (5e-5 * 30 * math.sqrt(2))
    )


def test_corollary_3_fails_over_a_trials_own_bound(tmp_path):
    """Trial 2's change 2.2e-3 is below trial 1's bound but over its own (2.12e-3)."""
    root = write_run(tmp_path, MU_2, max_weight_change=[4.0e-3, 2.2e-3])
    assert verdict(root, "Corollary 3") == "fails"


def test_corollary_3_reads_the_bound_from_the_config(tmp_path):
    config = paper_config(network={"learning_rate": 1e-4})
    root = write_run(tmp_path, MU_2, config=config, max_weight_change=[4.0e-3, 2.2e-3])
    assert verdict(root, "Corollary 3") == "holds"


def test_corollary_3_fails_on_an_infinite_weight_norm(tmp_path):
    root = write_run(tmp_path, MU_2, weight_norm=[1.0, math.inf])
    assert verdict(root, "Corollary 3") == "fails"


def test_corollary_3_without_a_network_is_not_applicable(tmp_path):
    root = write_run(
        tmp_path,
        MU_2,
        config=paper_config(network={"enabled": False}),
        weight_norm=[0.0, 0.0],
        max_weight_change=[0.0, 0.0],
    )
    assert verdict(root, "Corollary 3") == "n/a"


# ---------------------------------------------------------------- Proposition 1


def weight_logs(pairs: dict, n_weights=7, n_samples=41, seed=3) -> dict:
    """Logs for trials p and p + 1 (p in pairs) whose within-trial weight changes differ by
    pairs[p] relative: trial p changes by a f(t), trial p + 1 by a (1 + r) f(t) (f(0) = 0),
    each from its own start Theta(p, 0); trial p + 1 has one sample more."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1e-3, 1e-3, (n_weights, 1))
    f = np.linspace(0.0, 1.0, n_samples) ** 2
    logs = {}
    for p, r in pairs.items():
        logs[p] = rng.uniform(-1, 1, (n_weights, 1)) + a * f
        start = rng.uniform(-1, 1, (n_weights, 1))
        # the extra sample would change the ratio if it were compared
        logs[p + 1] = np.hstack([start + a * (1.0 + r) * f, start + 5 * a])
    return logs


def test_weight_change_ratio_on_known_logs(tmp_path):
    root = write_run(tmp_path, MU, logs=weight_logs({5: 0.3, 10: 0.02}))
    results = ResultsDirectory(root)
    assert claims.weight_change_ratio(results, 5) == pytest.approx(0.3, rel=1e-9)
    assert claims.weight_change_ratio(results, 10) == pytest.approx(0.02, rel=1e-9)
    assert claims.weight_change_ratio(results, 6) is None  # no log of trial 7


def test_weight_change_ratio_without_weights_in_the_log(tmp_path):
    root = write_run(tmp_path, MU)
    logs = ResultsDirectory(root).log_path(5).parent
    logs.mkdir()
    for trial in (5, 6):
        np.savez(ResultsDirectory(root).log_path(trial), times=np.zeros(3))
    assert claims.weight_change_ratio(ResultsDirectory(root), 5) is None


@pytest.mark.parametrize(
    "pairs, expected",
    [
        ({5: 0.05, 10: 0.08}, "holds"),
        ({5: 0.05, 10: 0.3}, "partly"),  # the worse pair decides
        ({5: 0.3, 10: 1.5}, "fails"),
        ({5: 0.05}, "holds"),  # only one pair logged
        ({}, "n/a"),
    ],
)
def test_proposition_1_verdicts(tmp_path, pairs, expected):
    root = write_run(tmp_path, MU, logs=weight_logs(pairs))
    assert verdict(root, "Proposition 1") == expected


# ---------------------------------------------------------------- Theorem 2


def theorem_2(tmp_path, mu):
    root = write_run(tmp_path, mu)
    return verdict(root, "Theorem 2"), claims.evaluate(root)


def test_theorem_2_holds_when_mu_falls_at_every_trial(tmp_path):
    result, m = theorem_2(tmp_path, MU)
    assert result == "holds"
    assert m["mu_rises_above_noise"] == 0
    assert m["largest_mu_rise"] == 0.0


def test_theorem_2_fails_on_a_rise_and_the_largest_rise_is_relative(tmp_path):
    result, m = theorem_2(tmp_path, [3.0, 3.3, 2.0, 1.0])
    assert result == "fails"
    assert m["mu_rises_above_noise"] == 1
    assert m["largest_mu_rise"] == pytest.approx(0.1)  # 0.3 / 3.0, not 0.3


def test_largest_rise_is_the_largest_relative_one(tmp_path):
    """Rises of 1.0 (from 10: 10 %) and 0.5 (from 1: 50 %): the largest is 0.5."""
    _, m = theorem_2(tmp_path, [10.0, 11.0, 1.0, 1.5, 1.0])
    assert m["mu_rises_above_noise"] == 2
    assert m["largest_mu_rise"] == pytest.approx(0.5)


def test_theorem_2_ignores_rises_below_the_noise(tmp_path):
    result, m = theorem_2(tmp_path, [3.0, 3.0 * (1 + 1e-12), 2.0])
    assert result == "holds"
    assert m["mu_rises_above_noise"] == 0
    assert 0.0 < m["largest_mu_rise"] < claims.NOISE


@pytest.mark.parametrize("mu", [[7.1] * 5, [7.1, 7.1 * (1 - 1e-13), 7.1 * (1 - 2e-13)]])
def test_theorem_2_fails_when_mu_does_not_move(tmp_path, mu):
    result, m = theorem_2(tmp_path, mu)
    assert result == "fails: mu does not move"
    assert m["largest_mu_rise"] == 0.0


def test_theorem_2_with_one_trial_is_not_applicable(tmp_path):
    assert theorem_2(tmp_path, [3.0])[0] == "n/a"


# ---------------------------------------------------------------- the conjecture


def test_conjecture_holds_when_both_errors_fall(tmp_path):
    assert verdict(write_run(tmp_path, MU), "Conjecture") == "holds"


@pytest.mark.parametrize("column", ["position_error", "force_error"])
def test_conjecture_fails_when_one_error_does_not_fall(tmp_path, column):
    rising = [1.0, 0.9, 0.8, 0.8, 0.9, 1.01]
    assert verdict(write_run(tmp_path / "rise", MU, **{column: rising}), "Conjecture") == "fails"
    flat = [1.0, 0.9, 0.8, 0.8, 0.9, 1.0 - 1e-12]  # a fall within the noise
    assert verdict(write_run(tmp_path / "flat", MU, **{column: flat}), "Conjecture") == "fails"


def test_conjecture_not_applicable(tmp_path):
    assert verdict(write_run(tmp_path / "one", [3.0]), "Conjecture") == "n/a"
    zero = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    assert verdict(write_run(tmp_path / "zero", MU, force_error=zero), "Conjecture") == "n/a"


# ---------------------------------------------------------------- report and table


def test_report_lists_every_claim(tmp_path):
    root = write_run(tmp_path, MU, logs=weight_logs({5: 0.05, 10: 0.05}))
    lines = claims.report(root).splitlines()
    assert lines[0] == f"{root}: 6 trials, 0.6 s of trials"
    assert lines[1].startswith("mu_p: 1: 3.0000, 2: 2.5000, 5: 1.7000")
    assert len(lines) == 2 + len(CLAIMS)
    for line, claim in zip(lines[2:], CLAIMS):
        assert line.startswith(f"- {claim}") and ": holds (" in line


def test_claims_table_layout(tmp_path):
    good = write_run(tmp_path / "good", MU, logs=weight_logs({5: 0.05, 10: 0.05}))
    bad = write_run(
        tmp_path / "bad",
        [3.0, 3.3],
        trials_asked=4,
        peak_residual=[1e-3, 1e-8],
        max_weight_change=[1.0, 1.0],
        position_error=[1.0, 2.0],
    )
    lines = claims.claims_table([good, bad]).splitlines()
    assert lines[:2] == ["| claim | good | bad |", "|---|---|---|"]
    for line, claim in zip(lines[2:7], CLAIMS):
        cells = [c.strip() for c in line.strip("|").split("|")]
        assert cells[0].startswith(claim)
        assert cells[1].startswith("**holds**: ")
        assert cells[2].startswith("**fails**: " if claim != "Proposition 1" else "**n/a**: ")
    reached = [p for p in (1, 2, 5, 10, 50, 100, 250) if p <= len(MU)]  # rows of trials run
    rows = 7 + len(reached)
    assert [line.split("|")[1].strip() for line in lines[7:rows]] == [f"mu_{p}" for p in reached]
    assert lines[7] == "| mu_1 | 3.0000 | 3.0000 |"
    assert lines[9] == "| mu_5 | 1.7000 |  |"
    assert lines[rows] == "| wall time of the trials | 0.6 s | 0.2 s |"
    assert len(lines) == rows + 1
