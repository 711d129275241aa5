"""A config is built in layers (defaults, the file's base chain, the file, the scenario, each
--set) and checked at load: `paper` is the defaults, a --set changes that one field, a config
survives its own YAML, and a bad value stops with one line naming the field."""

import dataclasses as dc

import pytest

from mm_drake.config.schema import Config, ConfigError, config_from_yaml, load_config


def test_paper_is_the_defaults():
    assert load_config("paper") == Config()


def test_a_set_changes_one_field_on_top_of_the_base():
    working = load_config("working")
    changed = load_config("working", ["network.learning_rate=1e-3"])
    assert working.network.learning_rate != 1e-3
    assert changed.network.learning_rate == 1e-3
    assert dc.replace(changed, network=working.network) == working


@pytest.mark.parametrize("name", ["paper", "working", "robust", "three-arms"])
def test_a_config_survives_its_own_yaml(name):
    config = load_config(name)
    assert config_from_yaml(config.to_yaml()) == config


def test_a_bad_value_names_the_field_and_what_is_allowed():
    with pytest.raises(ConfigError) as error:
        load_config("working", ["network.learning_rate=-1"])
    message = str(error.value)
    assert "network.learning_rate" in message and "-1" in message
    assert "\n" not in message
