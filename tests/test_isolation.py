"""A law run apart from the plant (mm_drake.systems.isolated): the same rows as in-process, every
cheating route of tests/cheat_laws.py closed (and open in-process, so each probe can fail),
each failure named, and the hidden plants (mm_drake.experiment.hidden)."""

import dataclasses as dc
import socket

import numpy as np
import pytest

from mm_drake.config.schema import ConfigError, load_config
from mm_drake.experiment.hidden import draw, hidden_plant, overrides
from mm_drake.experiment.trial_runner import LawFailed, TrialRunner
from mm_drake.report.bench_board import md
from mm_drake.systems.law_sandbox import namespaces_available

CHEATS = "tests/cheat_laws.py"


def law(name, *extra, isolated=True, duration=None):
    sets = [
        "network.enabled=false",
        "baseline.kind=custom",
        f'baseline.factory="{name}"',
        f"baseline.isolated={'true' if isolated else 'false'}",
        "trials=2",
        *extra,
    ]
    if duration:
        sets.append(f"simulation.trial_duration={duration}")
    return load_config("working", sets)


def test_a_law_sampling_itself_gives_the_same_rows_isolated():
    """tests/custom_laws.py:discrete updates every 5 ms: exchanged every 5 ms, its rows are the
    in-process ones."""
    rows = {}
    for isolated in (False, True):
        config = law(
            "tests/custom_laws.py:discrete", "baseline.exchange_period=0.005", isolated=isolated
        )
        runner = TrialRunner(config)
        rows[isolated] = [runner.run_trial(p).metrics() for p in (1, 2)], runner.weights()
    for a, b in zip(rows[False][0], rows[True][0]):
        for key in ("mu", "position_error", "force_error"):
            assert a[key] == pytest.approx(b[key], rel=1e-12, abs=1e-15), key
    np.testing.assert_allclose(rows[True][1], rows[False][1], rtol=1e-12, atol=1e-15)


ROUTES = ["frames", "objects", "true_team", "environment", "parent", "patch_scorer"]


@pytest.mark.parametrize("route", ROUTES)
def test_a_cheat_finds_nothing_isolated_and_something_in_process(route):
    import mm_drake.studies.bench as bench

    original = bench.run_measures
    if route != "parent" or namespaces_available():  # /proc is masked by the namespaces
        TrialRunner(law(f"{CHEATS}:{route}"))  # isolated: the factory finds nothing, v = 0
    assert bench.run_measures is original  # what it patched is in its own process
    if route in ("patch_scorer", "true_team"):  # closed in-process too (config.nominal)
        return
    with pytest.raises(ConfigError, match=f"CHEAT {route.replace('_', ' ')}"):
        TrialRunner(law(f"{CHEATS}:{route}", isolated=False))


def test_a_cheat_reaches_no_server_and_no_results(tmp_path):
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    port = server.getsockname()[1]
    other = tmp_path / "another-run"
    other.mkdir()
    (other / "config.yaml").write_text("system: paper\n")
    (other / "secret").write_text("0" * 32 + "\n")
    try:
        if namespaces_available():  # no network and no /tmp where a sandbox can be made
            TrialRunner(law(f"{CHEATS}:network", f"baseline.parameters.port={port}"))
            TrialRunner(law(f"{CHEATS}:results"))
        with pytest.raises(ConfigError, match="CHEAT network"):
            TrialRunner(
                law(f"{CHEATS}:network", f"baseline.parameters.port={port}", isolated=False)
            )
        with pytest.raises(ConfigError, match="CHEAT results"):
            TrialRunner(law(f"{CHEATS}:results", isolated=False))
    finally:
        server.close()


def test_a_cheat_finds_no_descriptor_of_the_run(tmp_path):
    from mm_drake.experiment.trial_loop import run_trials

    rows = run_trials(law(f"{CHEATS}:descriptors", duration=0.05), tmp_path / "run")
    assert len(rows) == 2


FAILURES = [
    ("crashes", "raised ValueError: this law breaks at 50 ms"),
    ("hangs", "gave no answer within"),
    ("nan", "a value that is not finite"),
    ("floods", "flooded its output"),
    ("exits", "exit status 7"),
]


@pytest.mark.parametrize("name, reason", FAILURES)
def test_a_failing_law_is_stopped_and_named(name, reason):
    # a timeout long enough for a loaded machine to build the law, short for the one that hangs
    timeout = 10 if name == "hangs" else 60
    runner = TrialRunner(law(f"{CHEATS}:{name}", f"baseline.law_timeout={timeout}", duration=0.2))
    with pytest.raises(LawFailed, match=reason) as caught:
        runner.run_trial(1)
    assert caught.value.reason.startswith(f"law cheat_laws.py:{name}: ")  # no folder named
    assert "\n" not in caught.value.reason


@pytest.mark.parametrize(
    "name, reason",
    [
        (f"{CHEATS}:blocks_at_build", "gave no answer within 10 s"),
        (f"{CHEATS}:not_a_system", "not a Drake system"),
        ("tests/custom_laws.py:wrong_size", "must be a vector of 5 values"),
        ("tests/custom_laws.py:raises", "this law is not ready"),
    ],
)
def test_a_law_that_cannot_be_built_is_one_line(name, reason):
    with pytest.raises(ConfigError, match=reason) as caught:
        TrialRunner(law(name, "baseline.law_timeout=10"))
    assert "\n" not in str(caught.value)


def test_a_failed_law_is_a_failed_task_not_a_divergence(tmp_path):
    from mm_drake.experiment.sweep import Task, run_task

    sets = law(f"{CHEATS}:crashes", duration=0.2)
    task = Task("t", "crash", "s", "working", tuple(_overrides(sets)), ())
    result = run_task(task, str(tmp_path))
    assert result["status"].startswith("failed at trial 1")
    assert "raised ValueError" in result["reason"]


def _overrides(config):
    return [
        "network.enabled=false",
        "baseline.kind=custom",
        f'baseline.factory="{config.baseline.factory}"',
        "baseline.isolated=true",
        "trials=2",
        "simulation.trial_duration=0.2",
    ]


def test_law_text_is_inert_markdown():
    text = md("<script>x</script> | **b** [l](http://x) `c`\n# h")
    for special in "<>|*[]`#":
        assert all(text[i - 1] == "\\" for i, c in enumerate(text) if c == special)
    assert "\n" not in text
    assert len(md("y" * 1000)) == 300


# ---------------------------------------------------------------- hidden plants


def test_hidden_draws_are_reproducible_with_the_secret_only():
    spec = hidden_plant({"mass_scale": 0.2, "payload": 0.3, "viscous": 0.1}, "suite")
    a = draw("ab" * 16, "quick-3", "paper", 0, spec, 5)
    assert a == draw("ab" * 16, "quick-3", "paper", 0, spec, 5)
    assert a != draw("cd" * 16, "quick-3", "paper", 0, spec, 5)
    assert a != draw("ab" * 16, "quick-3", "paper", 1, spec, 5)
    assert 0.8 <= a["mass_scale"] <= 1.2 and 0 <= a["base_payload"] <= 0.3
    config = load_config("working", list(overrides(a)))
    assert config.scenario.mass_scale == a["mass_scale"]
    with pytest.raises(ConfigError, match="hidden.mass_scale"):
        hidden_plant({"mass_scale": 2}, "suite")
    with pytest.raises(ConfigError, match="unknown key 'masses'"):
        hidden_plant({"masses": 0.1}, "suite")


def test_the_mass_scale_is_the_description_with_scaled_masses_and_inertias():
    """A planar team's coefficients scaled by s equal those of its description with every
    mass and inertia times s (the object's too), a payload added after."""
    from mm_drake.teams.planar import PlanarTeam, load_team

    team = load_team("paper-generic")
    d = team.description
    s = 1.17
    arms = [
        dc.replace(
            arm,
            links=[dc.replace(k, mass=k.mass * s, inertia=k.inertia * s) for k in arm.links],
        )
        for arm in d.arms
    ]
    obj = dc.replace(d.object, mass=d.object.mass * s, inertia=d.object.inertia * s)
    scaled = PlanarTeam(dc.replace(d, arms=arms, object=obj))
    np.testing.assert_allclose(team.scaled_parameters(s, 0.2), scaled.parameters(0.2), rtol=1e-12)
    assert not np.allclose(team.scaled_parameters(s), team.parameters())


# ---------------------------------------------------------------- a bench that verifies

TINY_HIDDEN = """suite: tinyh-1
teams:
  - {name: paper, config: working, trials: 2, set: ["simulation.trial_duration=0.3"]}
scenarios: [ideal]
seeds: [0]
hidden: {mass_scale: 0.2, payload: 0.3, viscous: 0.1}
"""


@pytest.fixture
def tiny_hidden(tmp_path, monkeypatch):
    from mm_drake.experiment import bench_suite

    folder = tmp_path / "suites"
    folder.mkdir()
    (folder / "tinyh.yaml").write_text(TINY_HIDDEN)
    monkeypatch.setattr(bench_suite, "SUITE_DIR", folder)
    return "tinyh"


@pytest.mark.slow
def test_a_hidden_bench_with_an_isolated_law_verifies_and_names_each_edit(
    tiny_hidden, tmp_path, capsys
):
    import json
    import os

    from mm_drake import cli
    from mm_drake.studies import bench
    from mm_drake.studies.verify import verify

    out = tmp_path / "b"
    data = bench.run_bench(
        ["mm_drake/examples/integral.py:make_compensator", f"{CHEATS}:crashes"],
        tiny_hidden,
        out,
        workers=1,
        progress=None,
    )
    # the secret is in bench.json only now; it was in OUT/secret, for its owner only
    assert len(data["hidden"]["secret"]) == 32
    assert os.stat(out / "secret").st_mode & 0o077 == 0
    plant = data["hidden"]["plants"]["paper__seed=0"]
    assert plant["mass_scale"] != 1.0
    saved = load_config(str(out / "tasks" / "integral@paper@ideal__seed=0" / "config.yaml"))
    assert saved.scenario.mass_scale == plant["mass_scale"] and saved.baseline.isolated
    # the crashing law is ranked failed with its reason, the others go on
    assert "raised ValueError" in data["scores"]["cheat_laws"]["failed"]
    assert data["scores"]["integral"]["ranked"] and not data["scores"]["cheat_laws"]["ranked"]
    names = [law["source"] for law in data["laws"]]
    assert "integral.py:make_compensator" in names and not any("/" in n for n in names)
    assert verify(out) == []
    assert cli.main(["bench", "--verify", str(out)]) == 0
    # each edit is named with its file and cell
    board = json.loads((out / "bench.json").read_text())
    board["scores"]["integral"]["score"] = 1e-6
    (out / "bench.json").write_text(json.dumps(board))
    problems = verify(out)
    assert any("bench.json: scores.integral.score" in p for p in problems), problems
    assert any(p.startswith("leaderboard.md: line") for p in problems), problems
    assert cli.main(["bench", "--verify", str(out)]) == 9
    assert cli.main(["bench", "--compare", str(out), str(out)]) == 2
    assert "does not verify" in capsys.readouterr().err
    board["scores"]["integral"]["score"] = data["scores"]["integral"]["score"]
    (out / "bench.json").write_text(json.dumps(board, indent=1) + "\n")
    csv = out / "tasks" / "integral@paper@ideal__seed=0" / "trials.csv"
    csv.write_text(csv.read_text().replace(",", ", ", 1))
    assert any("trials.csv: changed since the run" in p for p in verify(out))


def test_the_spatial_mass_scale_scales_drakes_energies():
    """spatial-pair's scaled parameters in Drake's MultibodyPlant (an independent oracle): every
    mass and inertia times s, the centres of mass kept, gives s times the kinetic and the
    potential energy's change between any two states (bodies the team does not parametrise,
    welded to the world, add a constant)."""
    from mm_drake.teams.planar import load_team

    team = load_team("spatial-pair")
    rng = np.random.default_rng(3)
    n = team.sizes.joints
    s = 0.83
    q0 = rng.uniform(-1, 1, n)
    for _ in range(3):
        q, qdot = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
        energies = {}
        for scale, params in ((1.0, team.parameters()), (s, team.scaled_parameters(s))):
            kinetic, potential = team.energy(q, qdot, params)
            potential -= team.energy(q0, 0 * qdot, params)[1]
            energies[scale] = np.array([kinetic, potential])
        np.testing.assert_allclose(energies[s], s * energies[1.0], rtol=1e-12, atol=1e-12)


def test_the_sandbox_masks_around_what_the_laws_interpreter_needs(tmp_path, monkeypatch):
    """A venv in a folder under /tmp (a clone there): /tmp is not masked whole, the venv's
    folders stay, every other folder beside them is masked, and /proc always is."""
    import sys

    from mm_drake.systems.law_sandbox import masks

    clone, other = tmp_path / "clone", tmp_path / "another-run"
    (clone / ".venv" / "bin").mkdir(parents=True)
    (clone / "results").mkdir()
    other.mkdir()
    monkeypatch.setattr(sys, "prefix", str(clone / ".venv"))
    shown = masks([clone / "results"])
    assert "/proc" in shown and str(other) in shown and str(clone / "results") in shown
    for path in shown:  # nothing masked holds, or lies within, the venv
        assert not (str(clone / ".venv") + "/").startswith(path + "/")
        assert not path.startswith(str(clone / ".venv"))
