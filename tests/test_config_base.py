"""Configs that say where they start: `base: NAME_OR_PATH`, and the defaults (= paper) for a
file without one, the same in load_config, Config() and the CLI."""

import dataclasses as dc

import pytest

from mm_drake import cli
from mm_drake.config.scenarios import SCENARIOS, scenario_overrides
from mm_drake.config.schema import Config, ConfigError, config_origin, load_config
from mm_drake.experiment.results import read_trials_csv


def test_a_file_without_base_starts_from_the_defaults_which_are_paper(tmp_path):
    assert load_config("paper") == Config().validate()
    assert load_config() == Config().validate()
    path = tmp_path / "mine.yaml"
    path.write_text("network: {learning_rate: 1.0e-3}\n")
    expected = Config()
    expected.network.learning_rate = 1e-3
    assert load_config(str(path)) == expected.validate()
    assert config_origin(str(path)) == (
        f"{path} <- defaults (= paper, the paper's literal settings)"
    )


def test_base_working_and_one_override_is_working_with_it(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text("base: working\nnetwork: {learning_rate: 1.0e-3}\n")
    assert load_config(str(path)) == load_config("working", ["network.learning_rate=1e-3"])
    assert load_config(str(path)) != load_config("working")
    assert config_origin(str(path)).startswith(f"{path} <- working <- defaults")


def test_base_working_and_one_override_learns(tmp_path, capsys):
    """The issue's file: on the defaults (paper) it learns nothing; on `working` it does."""
    for name, text in (("nobase", ""), ("onworking", "base: working\n")):
        path = tmp_path / f"{name}.yaml"
        path.write_text(text + "network: {learning_rate: 1.0e-3}\n")
        assert (
            cli.main(
                [
                    "run",
                    "--config",
                    str(path),
                    "--trials",
                    "3",
                    "--out",
                    str(tmp_path / name),
                    "--no-figures",
                ]
            )
            == 0
        )
        first = capsys.readouterr().out.splitlines()[0]
        assert first.startswith(f"mm-drake: config {path} <- ")
    flat = [r["mu"] for r in read_trials_csv(tmp_path / "nobase" / "trials.csv")]
    learns = [r["mu"] for r in read_trials_csv(tmp_path / "onworking" / "trials.csv")]
    assert flat[0] == pytest.approx(7.1006, abs=1e-4) and max(flat) - min(flat) < 1e-9
    assert learns[2] < 0.85 * learns[0]


def test_bases_chain_relative_to_the_file_naming_them(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "middle.yaml").write_text("base: working\ngains: {kp: [60.0, 60.0]}\n")
    (tmp_path / "top.yaml").write_text("base: sub/middle.yaml\ntrials: 7\n")
    config = load_config(str(tmp_path / "top.yaml"), ["trials=8"])
    assert config == load_config("working", ["gains.kp=[60, 60]", "trials=8"])
    assert config_origin(str(tmp_path / "top.yaml")) == (
        f"{tmp_path / 'top.yaml'} <- {tmp_path / 'sub' / 'middle.yaml'} <- working <- defaults "
        "(= paper, the paper's literal settings)"
    )


@pytest.mark.parametrize(
    "text, words",
    [
        ("base: [working]\n", "base: must name a config"),
        ("base: nowhere\n", "unknown name 'nowhere'"),
        ("base: missing.yaml\n", "cannot read"),
        ("base: a.yaml\n", "the bases form a cycle"),
        ("base: working\nnetwork: {colour: blue}\n", "network.colour: unknown field"),
    ],
)
def test_bad_bases_are_one_line(tmp_path, text, words, capsys):
    (tmp_path / "a.yaml").write_text(text)
    with pytest.raises(ConfigError, match=words):
        load_config(str(tmp_path / "a.yaml"))
    assert (
        cli.main(["run", "--config", str(tmp_path / "a.yaml"), "--out", str(tmp_path / "o")])
        == cli.EXIT_BAD_INPUT
    )
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err
    assert not (tmp_path / "o").exists()


def test_an_error_in_a_base_names_the_base(tmp_path):
    (tmp_path / "b.yaml").write_text("gains: {kp: [-1.0, 50.0]}\n")
    (tmp_path / "a.yaml").write_text("base: b.yaml\n")
    (tmp_path / "c.yaml").write_text("network: {colour: 1}\n")
    (tmp_path / "d.yaml").write_text("base: c.yaml\n")
    with pytest.raises(ConfigError, match=r"gains.kp\[0\]"):
        load_config(str(tmp_path / "a.yaml"))  # the range check is on the whole config
    with pytest.raises(ConfigError, match=r"^base '.*c.yaml': network.colour: unknown field"):
        load_config(str(tmp_path / "d.yaml"))


def test_a_named_config_may_name_a_base(tmp_path, monkeypatch):
    import mm_drake.config.schema as config_module

    (tmp_path / "parent.yaml").write_text("base: child-of-nothing.yaml\ntrials: 7\n")
    (tmp_path / "child-of-nothing.yaml").write_text("gains: {kp: [60.0, 60.0]}\n")
    (tmp_path / "child.yaml").write_text(
        "# a named config on another\nbase: parent\nnetwork: {learning_rate: 1.0e-4}\n"
    )
    monkeypatch.setattr(config_module, "CONFIG_DIR", tmp_path)
    config = load_config("child")
    assert (config.trials, config.gains.kp, config.network.learning_rate) == (7, [60.0, 60.0], 1e-4)
    assert config_origin("child").startswith("child <- parent <- child-of-nothing <- defaults")


def test_base_is_not_a_set_override():
    with pytest.raises(ConfigError, match="base is named in a config file"):
        load_config("working", ["base=paper"])


def test_named_scenarios_are_the_comparison_sweeps_and_size_to_the_system():
    assert list(SCENARIOS) == [
        *("ideal", "noise", "wear", "payload", "start-pose"),  # the comparison sweep's
        *("real-loop", "ideal-loop"),  # the control loop's (docs/LOOP.md)
    ]
    three = load_config("three-arms")
    sizes = three.team().sizes
    for name in SCENARIOS:
        config = load_config("three-arms", scenario_overrides(name, sizes))
        assert len(config.scenario.friction_viscous) == sizes.joints
        assert len(config.scenario.initial_offset_deg) == sizes.independent
    wear = load_config("working", scenario_overrides("wear"))
    assert wear.scenario == dc.replace(
        Config().scenario,
        friction_viscous=[0.5] * 5,
        friction_coulomb=[0.2] * 5,
        friction_growth=0.02,
    )
    with pytest.raises(ConfigError, match="unknown name 'rust'"):
        scenario_overrides("rust")
