"""`baseline.factory`: the callable a config names for its own compensator
('package.module:callable' or 'path/to/file.py:callable'), found or refused in one line."""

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
    """Config.validate's check of `baseline.factory` with `baseline.kind: custom`."""
    if not text:
        raise ConfigError(
            "baseline.factory: baseline.kind custom needs a factory, "
            "'package.module:callable' or 'path/to/file.py:callable', got ''"
        )
    if not text.startswith(FROM_PYTHON):
        load_factory(text)


def error_line(error: BaseException) -> str:
    """The error and where in the user's code it was raised, on one line."""
    frames = traceback.extract_tb(error.__traceback__)
    where = f" ({frames[-1].filename}:{frames[-1].lineno})" if frames else ""
    return f"{type(error).__name__}: {' '.join(str(error).split())}{where}"
