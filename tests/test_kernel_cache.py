"""numba's cache of the kernels stays correct when a kernel module changes
(mm_drake.core.kernel_cache):
every kernel module installs the stamp before its kernels, every kernel is stamped, and an edit
of a callee's file recompiles a caller in another file (numba alone keeps the caller's old code)."""

import ast
import importlib
import json
import os
import pathlib
import shutil
import subprocess
import sys

import numba
import pytest

from mm_drake.core import kernel_cache

PACKAGE = kernel_cache.PACKAGE  # mm_drake/: the kernel modules lie in its subpackages
KERNEL_MODULES = [
    ".".join(p.relative_to(PACKAGE).with_suffix("").parts) for p in kernel_cache.kernel_modules()
]
STAMP = "core.kernel_cache"


def test_the_kernel_modules_are_found():
    expected = {
        "paper.appendix_g",
        "chain.closed_chain",
        "chain.planar_chain",
        "chain.spatial_kernel",
        "teams.planar",
        "teams.spatial",
        "chain.network",
    }
    assert expected <= set(KERNEL_MODULES)
    assert STAMP in KERNEL_MODULES  # it imports numba itself: in its own digest


@pytest.mark.parametrize("name", [m for m in KERNEL_MODULES if m != STAMP])
def test_every_kernel_module_installs_the_stamp_before_its_kernels(name):
    tree = ast.parse((PACKAGE / f"{name.replace('.', '/')}.py").read_text())
    first_kernel = min(
        (node.lineno for node in ast.walk(tree) if isinstance(node, ast.FunctionDef)
         and any("njit" in ast.unparse(d) or "jit(" in ast.unparse(d)
                 for d in node.decorator_list)),
        default=None,
    )  # fmt: skip
    stamp = [
        node.lineno
        for node in tree.body
        if isinstance(node, ast.ImportFrom)
        and node.level >= 1
        and (node.module or "").split(".")[-1] == "kernel_cache"
    ]
    assert stamp, f"{name}: add `from ..core.kernel_cache import KERNEL_DIGEST  # noqa: F401`"
    assert first_kernel is None or stamp[0] < first_kernel


@pytest.mark.parametrize("name", [m for m in KERNEL_MODULES if m != STAMP])
def test_every_cached_kernel_is_stamped_with_the_digest(name):
    module = importlib.import_module(f"mm_drake.{name}")
    kernels = [
        value
        for value in vars(module).values()
        if isinstance(value, numba.core.registry.CPUDispatcher)
        and value.py_func.__module__ == module.__name__
    ]
    # a module of register_jitable text only (team_base.newton_method) has no kernel of its
    # own: its text is in the digest, which is what recompiles the kernels that inline it
    assert kernels or "njit" not in pathlib.Path(module.__file__).read_text()
    for kernel in kernels:
        locator = kernel._cache._impl._locator
        assert getattr(locator, "mm_drake", False), (kernel, type(locator))
        assert locator.get_source_stamp()[1] == kernel_cache.KERNEL_DIGEST


_PROBE = """
import json, sys
import numpy as np
from numba.core import event
compiled = []
class Listener(event.Listener):
    def on_start(self, ev):
        compiled.append(ev.data["dispatcher"].py_func.__qualname__)
    def on_end(self, ev):
        pass
event.register("numba:compile", Listener())
from mm_drake.paper import appendix_g
assert appendix_g.__file__.startswith(sys.argv[1]), appendix_g.__file__
M = appendix_g.terms(np.full(5, 0.3), np.zeros(5), np.arange(1.0, 10.0))[0]
print(json.dumps({"m33": M[2, 2], "compiled": compiled}))
"""


@pytest.mark.slow
def test_an_edit_of_a_callee_in_another_file_recompiles_the_caller(tmp_path):
    """appendix_g.terms (appendix_g.py) links dynamics.mass_entries (dynamics.py) into its code:
    a copy of the package, run twice (compiled, then loaded from the cache), then with m33 = c1
    changed in dynamics.py only."""
    copy = tmp_path / "src"
    shutil.copytree(PACKAGE, copy / "mm_drake", ignore=shutil.ignore_patterns("__pycache__"))
    env = {**os.environ, "PYTHONPATH": str(copy), "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    env.pop("NUMBA_CACHE_LOCATOR_CLASSES", None)

    def probe():
        done = subprocess.run(
            [sys.executable, "-c", _PROBE, str(copy)],
            env=env,
            cwd=tmp_path,
            capture_output=True,
            text=True,
        )
        assert done.returncode == 0, done.stderr
        return json.loads(done.stdout.splitlines()[-1])

    first, again = probe(), probe()
    assert first["m33"] == 1.0 and "terms" in first["compiled"]
    assert again == {"m33": 1.0, "compiled": []}  # the cache is used
    dynamics = copy / "mm_drake" / "paper" / "dynamics.py"
    text = dynamics.read_text()
    assert text.count("    m33 = c1\n") == 1
    dynamics.write_text(text.replace("    m33 = c1\n", "    m33 = c1 + 1.0\n"))
    edited = probe()
    assert edited["m33"] == 2.0 and "terms" in edited["compiled"]


def test_two_saves_of_one_function_at_once_keep_both_entries(tmp_path, monkeypatch):
    """Two savers (processes of the precompile, a sweep's workers; threads here) adding
    overloads of one kernel at once: each key keeps its own data file (numba alone can give
    both one file, the index naming one key's file with the other's code)."""
    import threading
    import time

    from numba.core import caching

    load_index = caching.IndexDataCacheFile._load_index

    def slow_load_index(self):  # widens the window between reading the index and writing it
        overloads = load_index(self)
        time.sleep(0.2)
        return overloads

    monkeypatch.setattr(caching.IndexDataCacheFile, "_load_index", slow_load_index)
    stamp = ("source", kernel_cache.KERNEL_DIGEST)
    barrier = threading.Barrier(2)

    def save(key):
        cache = caching.IndexDataCacheFile(str(tmp_path), "kernel", stamp)
        barrier.wait()
        cache.save(key, f"code of {key}")

    threads = [threading.Thread(target=save, args=(key,)) for key in ("a", "b")]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    cache = caching.IndexDataCacheFile(str(tmp_path), "kernel", stamp)
    assert [cache.load(key) for key in ("a", "b")] == ["code of a", "code of b"]
    assert len(set(load_index(cache).values())) == 2
