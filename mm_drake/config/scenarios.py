"""The robustness scenarios by name (docs/BASELINES.md): `ideal`, `noise`, `wear`,
`payload`, `start-pose`, each a list of `key.path=value` overrides of the `scenario` (and
`force_sensor`) sections, defined here once. `mm-drake run --scenario wear` applies one before
the `--set` overrides; a sweep file's `scenarios:` may name them (`- wear`).

Lists are sized from the system: the paper's pair gives exactly the overrides of the comparison
sweep (scripts/comparison_sweep.yaml)."""

from __future__ import annotations

from ..core.layout import PAPER, Sizes
from .schema import ConfigError


def _same(value: float, count: int) -> str:
    return "[" + ", ".join([repr(value)] * count) + "]"


def _first_two(value: float, count: int) -> str:
    """(value, -value) on the first two entries, 0 on the others."""
    return "[" + ", ".join(repr((value, -value)[i] if i < 2 else 0.0) for i in range(count)) + "]"


# name -> (what it is, overrides as a function of the system's sizes)
SCENARIOS = {
    "ideal": ("the paper's ideal plant and sensors", lambda s: []),
    "noise": (
        "white measurement noise 2e-4 rad on q, 5e-3 rad/s on qdot, 0.05 N on lambda "
        "through a 30 ms force sensor, drawn afresh each trial",
        lambda s: [
            "scenario.noise_q=0.0002",
            "scenario.noise_qdot=0.005",
            "scenario.noise_lambda=0.05",
            "force_sensor.time_constant=0.03",
        ],
    ),
    "wear": (
        "joint friction, viscous 0.5 N m s/rad and Coulomb 0.2 N m, growing 2 % per trial",
        lambda s: [
            f"scenario.friction_viscous={_same(0.5, s.joints)}",
            f"scenario.friction_coulomb={_same(0.2, s.joints)}",
            "scenario.friction_growth=0.02",
        ],
    ),
    "payload": (
        "1 kg at the common tip from trial 125",
        lambda s: ["scenario.payload_mass=1.0", "scenario.payload_trial=125"],
    ),
    "start-pose": (
        "the arms start 2 deg off the reference in the first two independent joints "
        "(+2 and -2 deg: the paper's q21 and q22; 0 in any others)",
        lambda s: [f"scenario.initial_offset_deg={_first_two(2.0, s.independent)}"],
    ),
}


# The real control loop that the real-robot configs ship (docs/LOOP.md, docs/ROBOTS.md)
REAL_LOOP = [
    "loop.rate=sampled",
    "loop.period=0.001",
    "loop.measurement_delay=0.001",
    "loop.actuation_delay=0.001",
    "loop.saturation=urdf",
    "loop.quantization=encoder",
    "loop.encoder_counts=131072",
    "loop.force_noise=0.05",
    "loop.friction=urdf",
    "force_sensor.time_constant=0.03",
]
# The paper's ideal loop: continuous, exact sensors, no limits, no joint friction
IDEAL_LOOP = [
    "loop.rate=continuous",
    "loop.measurement_delay=0.0",
    "loop.actuation_delay=0.0",
    "loop.saturation=none",
    "loop.quantization=none",
    "loop.encoder_counts=131072",
    "loop.force_noise=0.0",
    "loop.friction=none",
    "force_sensor.time_constant=0.0",
]
SCENARIOS["real-loop"] = (
    "the real-robot configs' control loop: sampled at 1 kHz, 1 ms measurement and 1 ms "
    "actuation delay, torques saturated at the URDF effort limits, 2^17-count encoders, 0.05 N "
    "force noise through a 30 ms sensor, the URDF's joint damping and friction (a team without "
    "model files, such as the paper's pair, has neither limits nor friction from them)",
    lambda s: list(REAL_LOOP),
)
SCENARIOS["ideal-loop"] = (
    "the paper's continuous, ideal loop (for a real-robot config, whose loop is real-loop's)",
    lambda s: list(IDEAL_LOOP),
)


def scenario_names() -> list[str]:
    return list(SCENARIOS)


def scenario_overrides(name: str, sizes: Sizes = PAPER) -> list[str]:
    """The overrides of a named scenario for a system of `sizes`; ConfigError for an unknown
    name."""
    if name not in SCENARIOS:
        raise ConfigError(
            f"scenario: unknown name {name!r}; named scenarios are {', '.join(SCENARIOS)}"
        )
    return list(SCENARIOS[name][1](sizes))


def describe(name: str) -> str:
    return SCENARIOS[name][0]
