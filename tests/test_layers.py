"""The package's imports flow one way, and the folders are the layers: each package of mm_drake/
(in the order of PACKAGES, lowest first) imports only packages of its own layer or below (lazy
imports inside functions included); no module imports a private name of another module; there is
no import cycle between modules; every module lives in a package of the order (cli, the entry
point, is the only top-level module)."""

import ast
import pathlib

import pytest

PACKAGE = pathlib.Path(__file__).parents[1] / "mm_drake"

PACKAGES = [
    "core",
    "chain",
    "paper",
    "teams",
    "config",
    "systems",
    "diagram",
    "experiment",
    "viewer",
    "report",
    "studies",
    "cli",
    "testing",
    "examples",
]
LAYER = {name: layer for layer, name in enumerate(PACKAGES)}


def module_of(path: pathlib.Path) -> str:
    """The dotted name under mm_drake: "diagram.closed_loop", "cli", "config" (an __init__)."""
    parts = list(path.relative_to(PACKAGE).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {
    module_of(p): p
    for p in sorted(PACKAGE.rglob("*.py"))
    if "__pycache__" not in p.parts and p != PACKAGE / "__init__.py"
}


def package_of(module: str) -> str:
    return module.split(".")[0]


def imports(module: str):
    """(module imported, names imported) of every import of mm_drake anywhere in the file, as
    dotted names under mm_drake; `from X import y` yields X.y where y is a module."""
    path = MODULES[module]
    here = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = here[: len(here) - node.level + 1]
            source = ".".join(base + ([node.module] if node.module else []))
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("mm_drake"):
            source = node.module.removeprefix("mm_drake").lstrip(".")
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("mm_drake."):
                    yield alias.name.removeprefix("mm_drake."), []
            continue
        else:
            continue
        names = [alias.name for alias in node.names]
        submodules = [n for n in names if f"{source}.{n}".strip(".") in MODULES]
        for name in submodules:
            yield f"{source}.{name}".strip("."), []
        if source and len(submodules) < len(names):
            yield source, [n for n in names if n not in submodules]


def test_every_module_is_in_a_package_of_the_order():
    stray = sorted(m for m in MODULES if package_of(m) not in LAYER)
    assert not stray, f"mm_drake/: modules outside the packages of PACKAGES: {stray}"
    folders = {p.name for p in PACKAGE.iterdir() if p.is_dir() and any(p.glob("*.py"))}
    assert folders <= set(PACKAGES), f"add to PACKAGES: {sorted(folders - set(PACKAGES))}"
    assert all((PACKAGE / p / "__init__.py").exists() for p in folders), (
        "a package lacks __init__.py"
    )


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_flow_down_and_stay_public(module):
    for imported, names in imports(module):
        if imported not in MODULES:
            continue  # mm_drake itself
        mine, theirs = package_of(module), package_of(imported)
        assert theirs in LAYER, f"{module} imports {imported}, outside the layers"
        assert LAYER[theirs] <= LAYER[mine], (
            f"{module} ({mine}, layer {LAYER[mine]}) imports {imported} "
            f"({theirs}, layer {LAYER[theirs]})"
        )
        private = [name for name in names if name.startswith("_")]
        assert not private, f"{module} imports private names of {imported}: {private}"


def test_no_import_cycle():
    graph = {m: {i for i, _ in imports(m) if i in MODULES and i != m} for m in MODULES}
    done, active = set(), []

    def visit(node):
        if node in active:
            cycle = active[active.index(node) :] + [node]
            raise AssertionError("import cycle: " + " -> ".join(cycle))
        if node in done:
            return
        active.append(node)
        for child in sorted(graph.get(node, ())):
            # a package's __init__ is imported on the way to its modules: not an edge back
            if node.startswith(child + "."):
                continue
            visit(child)
        active.pop()
        done.add(node)

    for module in sorted(MODULES):
        visit(module)


def test_the_order_has_no_empty_package():
    present = {package_of(m) for m in MODULES}
    assert not [p for p in PACKAGES if p not in present], "a package of PACKAGES has no module"
