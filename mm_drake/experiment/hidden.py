"""Hidden plants: the true plant of each bench run drawn around the published one, with a secret.

A suite's `hidden:` section (from quick-3) states the distribution:

    hidden: {mass_scale: 0.2, payload: 0.3, viscous: 0.1}

Per team and seed (the same plant for every law and scenario, so the laws and the uncompensated
reference meet the same one), with u ~ U(0, 1) from a generator seeded by
HMAC-SHA256(secret, "SUITE|TEAM|SEED"):
- scenario.mass_scale = 1 + mass_scale (2 u - 1): every link's and the object's mass and
  inertia times it;
- scenario.base_payload = payload u kg at the held object in every trial;
- scenario.base_viscous = viscous u N m s/rad per joint.

The secret is drawn when a bench starts (secrets.token_hex), kept in OUT/SECRET_FILE (mode 0600;
an isolated law never sees OUT: mm_drake.systems.law_sandbox) and written into bench.json only
when the bench is done, with the draws. Knowing the shipped configs then does not give the
plant; `mm-drake bench --verify OUT` draws again from the recorded secret and checks every
task's saved config against it. The controller's nominal model stays the published one's.
"""

from __future__ import annotations

import dataclasses as dc
import hashlib
import hmac
import os
import pathlib
import secrets

import numpy as np

from ..core.checks import ConfigError

HIDDEN_KEYS = ("mass_scale", "payload", "viscous")
SECRET_FILE = "secret"


@dc.dataclass(frozen=True)
class HiddenPlant:
    mass_scale: float = 0.0  # half-width of the mass and inertia factor's range around 1
    payload: float = 0.0  # kg, the largest payload
    viscous: float = 0.0  # N m s/rad, the largest viscous friction per joint


def hidden_plant(entry, where: str) -> HiddenPlant | None:
    """A suite's `hidden:` mapping, checked (ConfigError naming the field)."""
    if entry is None:
        return None
    if not isinstance(entry, dict):
        raise ConfigError(f"{where}.hidden: must be a mapping of {', '.join(HIDDEN_KEYS)}")
    for key, value in entry.items():
        if key not in HIDDEN_KEYS:
            raise ConfigError(f"{where}.hidden: unknown key {key!r}; allowed: {HIDDEN_KEYS}")
        high = 0.9 if key == "mass_scale" else 100.0
        if isinstance(value, bool) or not isinstance(value, int | float) or not 0 <= value <= high:
            raise ConfigError(
                f"{where}.hidden.{key}: must be a number in [0, {high:g}], got {value!r}"
            )
    return HiddenPlant(**{k: float(v) for k, v in entry.items()})


def new_secret() -> str:
    return secrets.token_hex(16)


def draw(secret: str, suite: str, team: str, seed: int, spec: HiddenPlant, joints: int) -> dict:
    """The hidden plant of (suite, team, seed): scenario field -> value."""
    key = hmac.new(secret.encode(), f"{suite}|{team}|{seed}".encode(), hashlib.sha256).digest()
    rng = np.random.default_rng(int.from_bytes(key[:8], "little"))
    u = rng.uniform(0.0, 1.0, 2 + joints)
    return {
        "mass_scale": round(float(1.0 + spec.mass_scale * (2.0 * u[0] - 1.0)), 12),
        "base_payload": round(float(spec.payload * u[1]), 12),
        "base_viscous": [round(float(spec.viscous * x), 12) for x in u[2:]],
    }


def overrides(plant: dict) -> tuple:
    """The draw as the task's key.path=value items."""
    viscous = ", ".join(repr(float(x)) for x in plant["base_viscous"])
    return (
        f"scenario.mass_scale={plant['mass_scale']!r}",
        f"scenario.base_payload={plant['base_payload']!r}",
        f"scenario.base_viscous=[{viscous}]",
    )


def read_or_make_secret(out: pathlib.Path, resume: bool) -> str:
    """OUT/SECRET_FILE's secret (a resume) or a new one written there, readable by its owner
    only."""
    path = out / SECRET_FILE
    if path.is_file():
        text = path.read_text().strip()
        if len(text) == 32 and all(c in "0123456789abcdef" for c in text):
            return text
        raise ConfigError(f"--resume: {path}: not a bench secret (32 hex digits)")
    if resume:
        raise ConfigError(f"--resume: {path} is missing: the hidden plants cannot be drawn again")
    secret = new_secret()
    descriptor = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(descriptor, "w") as handle:
        handle.write(secret + "\n")
    return secret
