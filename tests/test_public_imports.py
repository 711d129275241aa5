"""The public imports: the config package re-exports load_config; the diagram package (the
assembly's home) re-exports build_diagram; the old top-level shims trials, team_systems and team
are gone, their names where the shims pointed."""

import importlib
import sys

import pytest

# The old top-level modules, removed (docs/CHANGES.md): where their names live
MOVED = {
    "trials": ("mm_drake.studies.run", ["TrialRunner", "run_experiment"]),
    "team_systems": ("mm_drake.systems.cooperative", ["CooperativePlant"]),
    "team": ("mm_drake.teams.planar", ["PAPER_TEAM", "load_team"]),
}


def test_load_config_is_the_config_package_s():
    from mm_drake.config import load_config
    from mm_drake.config.schema import load_config as the_one

    assert load_config is the_one


@pytest.mark.parametrize("old", sorted(MOVED))
def test_the_old_shims_are_gone_and_their_names_live_on(old):
    sys.modules.pop(f"mm_drake.{old}", None)
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module(f"mm_drake.{old}")
    new, names = MOVED[old]
    module = importlib.import_module(new)
    assert all(hasattr(module, name) for name in names)


def test_the_diagram_package_is_the_assembly_and_keeps_the_old_import():
    """mm_drake.diagram, once a shim of mm_drake.experiment.diagram, is the assembly's own
    package: `from mm_drake.diagram import build_diagram` works as before, without a warning."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        from mm_drake.diagram import build_diagram, make_simulator
        from mm_drake.diagram.closed_loop import build_diagram as the_one

    assert build_diagram is the_one and callable(make_simulator)
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("mm_drake.experiment.diagram")
