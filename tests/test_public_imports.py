"""The public imports issue 22 keeps across the move into packages: the config package
re-exports load_config; the old modules diagram, trials, team_systems and team are shims that
re-export their names with a DeprecationWarning (tests/test_layers.py: nothing imports a shim)."""

import importlib
import sys

import pytest

SHIMS = {
    "diagram": ["build_diagram"],
    "trials": ["TrialRunner", "run_experiment"],
    "team_systems": ["CooperativePlant"],
    "team": ["PAPER_TEAM", "load_team"],
}
MOVED = {
    "diagram": "mm_drake.experiment.diagram",
    "trials": "mm_drake.studies.run",
    "team_systems": "mm_drake.systems.cooperative",
    "team": "mm_drake.teams.planar",
}


def test_load_config_is_the_config_package_s():
    from mm_drake.config import load_config
    from mm_drake.config.schema import load_config as the_one

    assert load_config is the_one


@pytest.mark.parametrize("old", sorted(SHIMS))
def test_each_shim_warns_and_re_exports(old):
    sys.modules.pop(f"mm_drake.{old}", None)
    with pytest.warns(DeprecationWarning, match=f"mm_drake.{old} is deprecated"):
        shim = importlib.import_module(f"mm_drake.{old}")
    new = importlib.import_module(MOVED[old])
    for name in SHIMS[old]:
        assert getattr(shim, name) is getattr(new, name), name
