"""What a run was made from, recorded in its results directory: the `provenance` section of
config.yaml and a copy of the team description (description.yaml), so that a resume or a read
can tell whether an input changed since, and the directory stands on its own.

    provenance:
      mm_drake: 0.1.0                   # the package version that wrote the run
      config: my/mine.yaml <- working <- defaults (= paper, ...)   # where the config came from
      description:                      # null for system: paper (no file)
        source: /abs/path/team.yaml     # the file `system` named when the run started
        sha256: 3f1c...                 # its digest then
        copy: description.yaml          # the copy kept in the directory (model paths absolute)
        copy_sha256: 3f1c...
      models: {/abs/path/arm6.urdf: 9a0b...}   # a spatial description's model files
      factory: {name: /abs/f.py:make, file: /abs/f.py, sha256: 77de...}   # baseline custom

The digests are SHA-256 of the files' bytes. `changed(provenance)` lists every recorded file
whose digest differs now (or that is gone), each as one phrase naming the file.
"""

from __future__ import annotations

import hashlib
import pathlib

import yaml

from ..config.schema import Config
from ..core.factories import FROM_PYTHON, factory_file

COPY_NAME = "description.yaml"
SECTION = "provenance"
KEYS = ("mm_drake", "config", "description", "models", "factory")


def version() -> str:
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as installed

    try:
        return installed("mm_drake")
    except PackageNotFoundError:
        return "unknown (not installed)"


def digest(path) -> str | None:
    """SHA-256 of a file's bytes, None when it cannot be read."""
    try:
        return hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def description_source(config: Config) -> pathlib.Path | None:
    """The description file `system` names (None for the paper's pair)."""
    if config.system == "paper":
        return None
    from ..teams.description import description_path

    return description_path(config.system).resolve()


def model_files(description: pathlib.Path) -> list[pathlib.Path]:
    """The model files a (spatial) description loads; none for a planar one."""
    from ..teams.spatial_description import is_spatial, load_spatial_description

    if not is_spatial(str(description)):
        return []
    d = load_spatial_description(str(description))
    return sorted({d.model_path(arm) for arm in d.arms})


def description_copy(source: pathlib.Path) -> bytes:
    """The description's text as kept in a results directory: as written, but a spatial
    description's relative model paths made absolute (the copy is read from elsewhere)."""
    text = source.read_bytes()
    if not model_files(source):
        return text
    data = yaml.safe_load(text)
    for arm in data.get("arms", []):
        model = arm.get("model")
        if isinstance(model, str) and "://" not in model and not pathlib.Path(model).is_absolute():
            arm["model"] = str((source.parent / model).resolve())
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None).encode()


def record(config: Config, origin: str) -> tuple[dict, bytes | None]:
    """(the provenance section of a new run of `config`, the description copy's bytes)."""
    section = {"mm_drake": version(), "config": origin, "description": None, "models": {}}
    copy = None
    source = description_source(config)
    if source is not None:
        copy = description_copy(source)
        section["description"] = {
            "source": str(source),
            "sha256": digest(source),
            "copy": COPY_NAME,
            "copy_sha256": hashlib.sha256(copy).hexdigest(),
        }
        section["models"] = {str(path): digest(path) for path in model_files(source)}
    section["factory"] = None
    factory = config.baseline.factory
    if config.compensator_kind() == "custom" and not factory.startswith(FROM_PYTHON):
        path = factory_file(factory)
        section["factory"] = {
            "name": factory,
            "file": str(path) if path else None,
            "sha256": digest(path) if path else None,
        }
    return section, copy


def to_yaml(section: dict) -> str:
    return yaml.safe_dump({SECTION: section}, sort_keys=False, width=1000)


def changed(section: dict, root, factory: bool = True, package: bool = True) -> list[str]:
    """Each input of the record that is not as it was: the description copy in `root`, the
    model files, the factory's source (when `factory`), the package version (when
    `package`: a resume continues with this version's code; a read only reads)."""
    root = pathlib.Path(root)
    found = []
    described = section.get("description")
    if described:
        copy = root / described["copy"]
        if digest(copy) != described["copy_sha256"]:
            found.append(f"{copy} (the copy of the description the run used)")
    for path, recorded in (section.get("models") or {}).items():
        if digest(path) != recorded:
            found.append(f"the model file {path}" + ("" if digest(path) else " (gone)"))
    made = section.get("factory")
    if factory and made and made.get("file") and digest(made["file"]) != made["sha256"]:
        found.append(f"the factory's source {made['file']}")
    if package and section.get("mm_drake") != version():
        found.append(f"mm_drake {version()} (the run was made by {section.get('mm_drake')})")
    return found


def same_description(section: dict, config: Config) -> bool:
    """Whether the description `config.system` names now is the one the run used."""
    described = section.get("description")
    source = description_source(config)
    if described is None or source is None:
        return described is None and source is None
    return digest(source) == described["sha256"] or digest(source) == described["copy_sha256"]


def refresh(section: dict, config: Config) -> tuple[dict, bytes | None]:
    """The record after the user chose to go on with changed inputs (--accept-changed): every
    digest taken again, the description copied again from `config.system` where that is the
    recorded source (a copy in the directory is kept as it is)."""
    section = {**section, "mm_drake": version()}
    copy = None
    described = section.get("description")
    source = description_source(config)
    if described and source is not None and str(source) == described["source"]:
        copy = description_copy(source)
        section["description"] = {
            **described,
            "sha256": digest(source),
            "copy_sha256": hashlib.sha256(copy).hexdigest(),
        }
    section["models"] = {path: digest(path) for path in section.get("models") or {}}
    made = section.get("factory")
    if made and made.get("file"):
        section["factory"] = {**made, "sha256": digest(made["file"])}
    return section, copy


def check_section(section) -> str | None:
    """The first key a provenance section read back lacks (dotted), else None; a value of the
    wrong kind counts as lacking it."""
    if not isinstance(section, dict):
        return SECTION
    for key in KEYS:
        if key not in section:
            return f"{SECTION}.{key}"
    parts = {
        "description": ("source", "sha256", "copy", "copy_sha256"),
        "factory": ("name", "file", "sha256"),
    }
    for key, names in parts.items():
        value = section[key]
        if value is None:
            continue
        if not isinstance(value, dict):
            return f"{SECTION}.{key}"
        for name in names:
            if name not in value:
                return f"{SECTION}.{key}.{name}"
    described = section["description"]
    if described is not None and described["copy"] != COPY_NAME:
        return f"{SECTION}.description.copy"
    if not isinstance(section["models"], dict):
        return f"{SECTION}.models"
    return None
