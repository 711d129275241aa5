"""numba's on-disk cache of the package's compiled kernels, kept correct when any kernel module
changes.

numba keys a cached function (`@numba.njit(cache=True)`) on its own source file only, so a kernel
that calls a kernel of another module (team._plant_outputs calls planar.joint_dynamics and
closed_chain.plant_outputs, and links their code into its own) keeps its old machine code when
only the callee's file changes: numba's documented limitation ("cache invalidation fails to
recognize changes in symbols defined in a different file"). Here every kernel of the package is
stamped with `KERNEL_DIGEST`, the digest of all the package's kernel modules (its .py files that
import numba), so an edit of any of them recompiles every kernel at its next use. The cache
stays where numba puts it ($NUMBA_CACHE_DIR, else mm_drake/__pycache__, else the user's cache).

Every kernel module imports this module before its first `@numba.njit(cache=True)`
(tests/test_kernel_cache.py checks it); `python -m mm_drake.studies.precompile` fills the cache.

Processes that fill the cache at once (the precompile's workers, a sweep's on a cold cache) take
turns to save: numba saves an entry by reading a function's index, adding the entry under the
first free data-file name and writing both back, with no lock, and its load does not check that
a data file holds the key the index names. Two processes saving two overloads of one function
at once could so give both keys one file, and a later run one overload's machine code for the
other's. Here the package's saves hold an exclusive lock on a file in the cache folder
(`_locked_save`).
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import pathlib

import numba.core.caching as _caching

PACKAGE = pathlib.Path(__file__).resolve().parents[1]


def kernel_modules(package: pathlib.Path = PACKAGE) -> list[pathlib.Path]:
    """The package's modules that compile kernels (their text imports numba), sorted; in its
    subpackages too."""
    return sorted(
        path
        for path in package.rglob("*.py")
        if "import numba" in (text := path.read_text()) or "from numba" in text
    )


def kernel_digest(package: pathlib.Path = PACKAGE) -> str:
    """sha256 over the names and bytes of the kernel modules."""
    digest = hashlib.sha256()
    for path in kernel_modules(package):
        name = path.relative_to(package).as_posix()
        digest.update(name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


KERNEL_DIGEST = kernel_digest()


def _in_package(py_file: str) -> bool:
    return PACKAGE in pathlib.Path(py_file).resolve().parents


def _stamped(locator: type) -> type:
    """`locator` (one of numba's cache locators) for the package's files only, its source stamp
    extended with KERNEL_DIGEST."""

    class Stamped(locator):
        @classmethod
        def from_function(cls, py_func, py_file):
            if not _in_package(py_file):
                return None
            return super().from_function(py_func, py_file)

        def get_source_stamp(self):
            return (super().get_source_stamp(), KERNEL_DIGEST)

    Stamped.__name__ = Stamped.__qualname__ = f"MMDrake{locator.__name__}"
    return Stamped


def _locator_classes() -> list:
    impl = getattr(_caching, "CacheImpl", None) or _caching._CacheImpl  # numba < 0.61
    return impl._locator_classes


def cache_directory() -> pathlib.Path:
    """Where numba keeps this module's cache (numba keeps each kernel module's beside it: one
    folder per package, or NUMBA_CACHE_DIR); precompile's stamp lies here."""
    for locator in _locator_classes():
        found = locator.from_function(kernel_digest, __file__)
        if found is not None:
            return pathlib.Path(found.get_cache_path())
    raise RuntimeError(f"numba has no writable cache directory for {PACKAGE}")


LOCK_NAME = "mm_drake-cache.lock"
# numba's own save (also when this module is imported again after it replaced it)
_numba_save = getattr(
    _caching.IndexDataCacheFile.save, "__wrapped__", _caching.IndexDataCacheFile.save
)


def _locked_save(self, key, data) -> None:
    """numba's IndexDataCacheFile.save, for the package's kernels (their source stamp holds
    KERNEL_DIGEST) under an exclusive lock on LOCK_NAME in the cache folder: the index read, the
    data file's name chosen and both written by one process at a time."""
    stamp = self._source_stamp
    if not (isinstance(stamp, tuple) and KERNEL_DIGEST in stamp):
        return _numba_save(self, key, data)
    with open(os.path.join(self._cache_path, LOCK_NAME), "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        return _numba_save(self, key, data)


def _install() -> None:
    classes = _locator_classes()
    if any(getattr(c, "mm_drake", False) for c in classes):
        return
    stamped = [_stamped(c) for c in classes]
    for c in stamped:
        c.mm_drake = True
    classes[:0] = stamped
    _locked_save.__wrapped__ = _numba_save
    _caching.IndexDataCacheFile.save = _locked_save


_install()
