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


def one_by_one(name, overrides):
    """The readable form of load_config's --set: each override a layer of its own, in turn."""
    from mm_drake.config import schema

    layers = schema.config_layers(name)
    config = Config()
    for path, data in layers:
        config = schema.apply_layer(
            config,
            schema._with_system_near(schema._with_factory_near(data, path.parent), path.parent),
        )
    for item in overrides:
        config = schema.apply_layer(config, schema.override_layer(item))
    return config.validate()


def test_the_overrides_loaded_together_give_the_config_they_give_one_by_one():
    """load_config loads a run's --set overrides in one yaml_load_typed: the same config as one
    layer each, on every law and team of the standard suite's runs (40-odd overrides each,
    the seeds set twice), and where a mapping, a later value or the simulator's aliases meet."""
    from mm_drake.experiment.bench_suite import suite_tasks
    from mm_drake.studies.bench import choose

    suite, laws = choose((), "standard")
    tasks = suite_tasks(suite, laws)
    picked = {(task.variant, task.config): task for task in tasks}  # one run per law and team
    assert len(picked) >= 20
    cases = [(task.config, list(task.overrides)) for task in picked.values()]
    cases += [
        ("working", ["trials=3", "trials=4", "network.learning_rate=1e-3"]),
        (
            "working",
            [
                "network.enabled=false",
                "baseline.kind=custom",
                "baseline.factory=mm_drake.examples.integral:make_compensator",
                "baseline.parameters={a: 1}",
                "baseline.parameters.b=2",
            ],
        ),
        ("working", ["simulation.step=0.002", "simulation.simulator.max_step_size=0.001"]),
        ("working", ["scenario={noise_q: 0.001}", "scenario.noise_q=0.002"]),
    ]
    for name, overrides in cases:
        assert load_config(name, overrides) == one_by_one(name, overrides), (name, overrides)


def test_each_override_is_checked_even_where_a_later_one_sets_the_field_again():
    with pytest.raises(ConfigError, match="^trials: must be int, got 'many'$"):
        load_config("working", ["trials=many", "trials=3"])


def test_a_yaml_text_read_again_is_a_copy_of_its_own():
    """read_yaml parses a text once per process and hands out copies: a caller that changes
    what it got (config_layers pops `base:`) changes nothing the next reader gets."""
    from mm_drake.core.checks import read_yaml

    text = "base: working\nnetwork: {hidden_sizes: [4, 4]}\n"
    first = read_yaml(text, "t")
    first.pop("base")
    first["network"]["hidden_sizes"].append(9)
    assert read_yaml(text, "t") == {"base": "working", "network": {"hidden_sizes": [4, 4]}}
