"""mm_drake.config.schema: a config is validated once, at the entry point, and what flows down is
the
resolved config, frozen. The checks run once per config (a repeated `validate`, an equal config
read back from a results directory, a config that differs in another field than the desired
path), `validate` changes nothing it is given, and a field a later drake removed is taken at its
one value."""

import copy
import dataclasses as dc

import pytest

from mm_drake import cli
from mm_drake.config import resolve as resolve_module
from mm_drake.config import schema as config_module
from mm_drake.config import validation
from mm_drake.config.resolve import resolve
from mm_drake.config.scenarios import scenario_overrides
from mm_drake.config.schema import ConfigError, ScenarioConfig, config_from_yaml, load_config
from mm_drake.teams.planar import PAPER_TEAM

SHORT = ["simulation.trial_duration=0.1", "trials=2"]


@pytest.fixture
def checks(monkeypatch):
    """Counts the runs of the checks (Config.validate's check_consistency, the desired path's
    201 poses) and of load_config, from an empty cache."""
    counts = {"consistency": 0, "path": 0, "loads": 0}
    monkeypatch.setattr(validation, "VALIDATED", {})
    monkeypatch.setattr(validation, "PATHS_IN_REACH", {})
    monkeypatch.setattr(resolve_module, "RESOLVED", {})
    monkeypatch.setattr(resolve_module, "BY_ID", {})

    def counting(name, function):
        def counted(*args, **kwargs):
            counts[name] += 1
            return function(*args, **kwargs)

        return counted

    monkeypatch.setattr(
        validation,
        "check_consistency",
        counting("consistency", validation.check_consistency),
    )
    monkeypatch.setattr(PAPER_TEAM, "check_path", counting("path", PAPER_TEAM.check_path))
    monkeypatch.setattr(config_module, "load_config", counting("loads", load_config))
    return counts


def test_a_run_validates_its_config_once(tmp_path, checks, capsys):
    """`mm-drake run`: load_config, run_experiment, TrialRunner, build_diagram, then claims
    reading config.yaml back: the checks run once."""
    out = tmp_path / "run"
    argv = ["run", "--config", "working", "--out", out, "--no-figures"]
    assert cli.main([str(a) for a in argv] + [f"--set={s}" for s in SHORT]) == 0
    assert (out / "claims.md").exists()
    assert checks == {"consistency": 1, "path": 1, "loads": 1}


def test_a_scenario_loads_the_config_once(checks, capsys):
    assert cli.main(["config", "working", "--scenario", "wear", "--set", "trials=3"]) == 0
    assert checks == {"consistency": 1, "path": 1, "loads": 1}
    printed = capsys.readouterr().out
    expected = load_config("working", [*scenario_overrides("wear"), "trials=3"])
    assert printed.split("\n", 2)[2] == expected.to_yaml()


def test_a_validated_config_is_checked_again_only_when_it_changed(checks):
    """Loading checks the fields; the path in reach is resolve's (once per path)."""
    config = load_config("working")
    assert config.validate() is config and config.validated
    assert config_from_yaml(config.to_yaml()) == config  # e.g. a results directory's
    assert checks == {"consistency": 1, "path": 0, "loads": 0}
    assert resolve(config).config is config and resolve(config) is resolve(config)
    assert checks["path"] == 1
    other = dc.replace(config, trials=7).validate()  # another config, the same desired path
    assert resolve(other).config is other and other.trials == 7
    assert checks == {"consistency": 2, "path": 1, "loads": 0}
    config.keep_logs.append(0)  # a list changed in place (the freeze does not reach it)
    with pytest.raises(ConfigError, match=r"^keep_logs\[5\]: must be >= 1, got 0$"):
        config.validate()


def test_a_validated_config_is_frozen_and_its_copies_are_not():
    config = load_config("working")
    with pytest.raises(dc.FrozenInstanceError, match="Config.trials: a validated config"):
        config.trials = 3
    with pytest.raises(dc.FrozenInstanceError, match="NetworkConfig.learning_rate"):
        config.network.learning_rate = 1e-3
    changed = dc.replace(config, trials=3)
    assert not changed.validated and changed.validate().trials == 3
    duplicate = copy.deepcopy(config)  # e.g. Drake's yaml_load_typed of its defaults
    duplicate.network.learning_rate = 1e-3
    assert not duplicate.validated and config.network.learning_rate != 1e-3
    assert "_frozen" not in config.to_yaml()


def test_validate_sizes_lists_of_zeros_without_changing_what_it_is_given():
    """The zeros of the default lists (sized for the paper's pair) take the system's size in
    the resolved config; the config given keeps its own lists."""
    given = dc.replace(load_config("three-arms"), scenario=ScenarioConfig())
    resolved = given.validate()
    assert given.scenario.friction_viscous == [0.0] * 5
    assert given.scenario.initial_offset_deg == [0.0, 0.0]
    assert resolved.scenario.friction_viscous == [0.0] * 9
    assert resolved.scenario.initial_offset_deg == [0.0] * 3
    assert resolved.validated and not given.validated
    assert resolved == load_config("three-arms")


def test_a_simulator_field_a_later_drake_removed_is_taken_at_its_one_value(monkeypatch):
    """drake 1.58 has no publish_every_time_step; a config (or results directory) written with
    drake 1.51 names it with false. On any drake that loads; another value is one line."""
    working = load_config("working")
    assert load_config("working", ["simulation.simulator.publish_every_time_step=false"]) == (
        working
    )
    monkeypatch.setitem(config_module.REMOVED_SIMULATOR_FIELDS, "gone_field", False)
    assert load_config("working", ["simulation.simulator.gone_field=false"]) == working
    with pytest.raises(
        ConfigError,
        match=r"^simulation\.simulator\.gone_field: this drake \(drake [\d.]+\) has no such "
        r"setting and always behaves as gone_field: false; allowed: that value, got True$",
    ):
        load_config("working", ["simulation.simulator.gone_field=true"])
