"""`baseline.factory`: the callable a config names for its own compensator
('package.module:callable' or 'path/to/file.py:callable'), found or refused in one line.

Importing a factory runs its code, so it happens in one place only: `load_factory`, called when
the diagram is built with the custom compensator (mm_drake.systems.custom.make_custom: `mm-drake
run`,
`mm-drake sweep`, a `--resume` the user trusts with --trust-factory or the --config that names
it). Validating a config (`mm-drake config`, `run --check`, `sweep --check`, reading a results
directory) only checks the spelling (`check_factory`), and loading a config file
(mm_drake.config.schema.load_config) that the file or module exists (`factory_file`, which finds the
source file, for its digest, without importing it)."""

from __future__ import annotations

import importlib
import importlib.util
import pathlib
import sys
import traceback

from .checks import ConfigError

FROM_PYTHON = "<python>"


def split_factory(text: str) -> tuple[str, str]:
    where, sep, attribute = str(text).rpartition(":")
    if not sep or not where or not attribute.isidentifier():
        raise ConfigError(
            f"baseline.factory: must be 'package.module:callable' or "
            f"'path/to/file.py:callable', got {text!r}"
        )
    return where, attribute


def portable(text: str) -> str:
    """A law's name without the folders of the machine that ran it ('/home/me/laws/mine.py:make'
    -> 'mine.py:make', a config file by its file name); a module or named config as given."""
    where, sep, attribute = str(text).rpartition(":")
    if sep and where.endswith(".py"):
        return f"{pathlib.PurePath(where).name}:{attribute}"
    return pathlib.PurePath(text).name if str(text).endswith((".yaml", ".yml")) else str(text)


def load_factory(text: str):
    """The callable that `baseline.factory` names; ConfigError when it cannot be found."""
    where, attribute = split_factory(text)
    if where.endswith(".py"):
        path = pathlib.Path(where)
        if not path.is_file():
            raise ConfigError(f"baseline.factory: no file {where!r} (in {text!r})")
        name = "mm_drake_custom_" + "".join(c if c.isalnum() else "_" for c in str(path.resolve()))
        module = sys.modules.get(name)
        if module is None:
            spec = importlib.util.spec_from_file_location(name, path)
            module = importlib.util.module_from_spec(spec)
            sys.modules[name] = module
            try:
                spec.loader.exec_module(module)
            except Exception as error:
                del sys.modules[name]
                raise ConfigError(
                    f"baseline.factory: {where!r} failed to load: {error_line(error)}"
                ) from None
    else:
        try:
            module = importlib.import_module(where)
        except ImportError as error:
            raise ConfigError(
                f"baseline.factory: cannot import {where!r} ({error}); give an "
                f"importable module or 'path/to/file.py:{attribute}'"
            ) from None
        except Exception as error:
            raise ConfigError(
                f"baseline.factory: {where!r} failed to import: {error_line(error)}"
            ) from None
    factory = getattr(module, attribute, None)
    if factory is None:
        raise ConfigError(f"baseline.factory: {where!r} has no {attribute!r}")
    if not callable(factory):
        raise ConfigError(
            f"baseline.factory: {text!r} is a {type(factory).__name__}, not a callable"
        )
    return factory


def check_factory(text: str) -> None:
    """Config.validate's check of `baseline.factory` with `baseline.kind: custom`: its
    spelling only (a results directory's config is read where its factory's file need not
    exist); `factory_file` checks that the file exists. Nothing is imported."""
    if not text:
        raise ConfigError(
            "baseline.factory: baseline.kind custom needs a factory, "
            "'package.module:callable' or 'path/to/file.py:callable', got ''"
        )
    if not text.startswith(FROM_PYTHON):
        split_factory(text)


def factory_file(text: str) -> pathlib.Path | None:
    """The source file of the factory `text` names, found without importing anything (None
    for a module without a file, e.g. a built-in); ConfigError when there is none."""
    where, attribute = split_factory(text)
    if where.endswith(".py"):
        path = pathlib.Path(where)
        if not path.is_file():
            raise ConfigError(f"baseline.factory: no file {where!r} (in {text!r})")
        return path.resolve()
    spec = _module_spec(where)
    if spec is None:
        raise ConfigError(
            f"baseline.factory: cannot import {where!r} (no module of that name is found; "
            f"in {text!r}); give an importable module or 'path/to/file.py:{attribute}'"
        )
    origin = getattr(spec, "origin", None)
    return pathlib.Path(origin).resolve() if origin and pathlib.Path(origin).is_file() else None


def _module_spec(name: str):
    """The import spec of a dotted module name, looked up through sys.meta_path's finders as
    the import system does, but without executing any package on the way (None: not found)."""
    spec, path = None, None
    parts = name.split(".")
    if not all(part.isidentifier() for part in parts):
        return None
    for index in range(len(parts)):
        full = ".".join(parts[: index + 1])
        module = sys.modules.get(full)
        if module is not None and getattr(module, "__spec__", None) is not None:
            spec = module.__spec__
        else:
            spec = next(
                (
                    found
                    for finder in sys.meta_path
                    if hasattr(finder, "find_spec")
                    and (found := finder.find_spec(full, path)) is not None
                ),
                None,
            )
        if spec is None:
            return None
        path = spec.submodule_search_locations
        if path is None and index < len(parts) - 1:
            return None  # a module, not a package: it has no submodules
    return spec


def error_line(error: BaseException) -> str:
    """The error and where in the user's code it was raised, on one line."""
    frames = traceback.extract_tb(error.__traceback__)
    where = f" ({frames[-1].filename}:{frames[-1].lineno})" if frames else ""
    return f"{type(error).__name__}: {' '.join(str(error).split())}{where}"
