"""The package's imports flow one way, math -> systems -> diagram -> the runner -> reports ->
experiments (run_experiment: the trials, then their report) -> cli:
every module imports only modules of its own layer or below (lazy imports inside functions
included), no module imports a private name of another, and there is no import cycle."""

import ast
import pathlib

import pytest

PACKAGE = pathlib.Path(__file__).parents[1] / "mm_drake"

LAYERS = {
    0: {
        "checks",
        "layout",
        "parameters",
        "trajectory",
        "metrics",
        "factories",
        "exits",
        "kernel_cache",
        "out_dir",
    },
    1: {
        "kinematics",
        "dynamics",
        "planar",
        "closed_chain",
        "appendix_g",
        "network",
        "description",
        "team_base",
        "team",
        "learning_law",
        "spatial_description",
        "arm_models",
        "spatial_kernel",
        "spatial",
        "spatial_calculator",
        "start_pose",
    },
    2: {"config", "named_scenarios"},
    3: {
        "team_systems",
        "compensator",
        "estimator",
        "reference",
        "scenarios",
        "ilc",
        "adaptive",
        "custom",
        "nominal",
    },
    4: {"diagram", "open_loop"},
    5: {
        "provenance",
        "results",
        "runner",
        "trial_loop",
        "sweep",
        "cluster",
        "sensitivity",
        "numpy_loop",
        "descent",
        "seeds",
        "bench_suite",
    },
    6: {
        "claims",
        "plotting",
        "figures",
        "animation",
        "sweep_figures",
        "tables",
        "meshcat_scene",
        "spatial_scene",
        "docs",
        "graphviz",
        "bench",
        "bench_board",
        "joint_limits",
        "page_compression",
    },
    # run_experiment writes what `mm-drake run` writes: the trials, claims.md, the figures
    7: {"trials", "precompile"},
    8: {"cli"},
}
LAYER = {name: layer for layer, names in LAYERS.items() for name in names}


def imports(path: pathlib.Path):
    """(module imported, names imported) of every `from .x import ...` and `import mm_drake.x`
    anywhere in the file."""
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
            yield node.module.split(".")[0], [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 1:
            for alias in node.names:  # from . import x
                yield alias.name, []
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("mm_drake."):
            yield node.module.split(".")[1], [alias.name for alias in node.names]


MODULES = sorted(p.stem for p in PACKAGE.glob("*.py") if p.stem != "__init__")


def test_every_module_has_a_layer():
    assert not set(MODULES) - set(LAYER), f"add to LAYERS: {sorted(set(MODULES) - set(LAYER))}"


@pytest.mark.parametrize("module", MODULES)
def test_imports_flow_down_and_stay_public(module):
    for imported, names in imports(PACKAGE / f"{module}.py"):
        if imported not in LAYER:
            continue
        assert LAYER[imported] <= LAYER[module], (
            f"{module} (layer {LAYER[module]}) imports {imported} (layer {LAYER[imported]})"
        )
        private = [name for name in names if name.startswith("_")]
        assert not private, f"{module} imports private names of {imported}: {private}"


def test_no_import_cycle():
    graph = {
        m: {i for i, _ in imports(PACKAGE / f"{m}.py") if i in LAYER and i != m} for m in MODULES
    }
    done, active = set(), []

    def visit(node):
        if node in active:
            raise AssertionError(
                "import cycle: " + " -> ".join(active[active.index(node) :] + [node])
            )
        if node in done:
            return
        active.append(node)
        for child in graph.get(node, ()):
            visit(child)
        active.pop()
        done.add(node)

    for module in MODULES:
        visit(module)
