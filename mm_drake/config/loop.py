"""The real control loop's settings (the `loop:` section, schema.LoopConfig) resolved for a team:
the delays in samples, the effort limits and the joint friction; and the checks of the section
that involve other fields (docs/LOOP.md)."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..core.checks import ConfigError
from ..teams.limits import has_model_files, joint_friction, joint_limits

# How far a delay may lie from a whole number of periods (relative), for decimal periods such
# as 0.001 s that binary floating point does not hold exactly.
WHOLE = 1e-6


class LoopPlan(NamedTuple):
    """What the diagram builds of the loop: `period` (s; 0 continuous), `measurement_steps`
    and `actuation_steps` (the delays in periods), `effort_limits` (N m per joint, None: no
    saturation), `counts` (encoder counts per revolution, 0: no quantization), `force_noise`
    (std), `force_bias` (per entry of lambda), the joint friction (`viscous`, `coulomb`; N m
    s/rad and N m per joint) and `anti_windup`."""

    period: float
    measurement_steps: int
    actuation_steps: int
    effort_limits: np.ndarray | None
    counts: int
    force_noise: float
    force_bias: np.ndarray
    viscous: np.ndarray
    coulomb: np.ndarray
    anti_windup: bool

    @property
    def sampled(self) -> bool:
        return self.period > 0


def delay_steps(name: str, delay: float, period: float | None) -> int:
    """`delay` (s) in whole periods (`period` None: a continuous loop); ConfigError when it is
    not a whole number of them."""
    if delay == 0:
        return 0
    if period is None:
        raise ConfigError(
            f"loop.{name}: a delay needs a sampled loop: set loop.rate: sampled (and "
            f"loop.period, e.g. 0.001), got {name} {delay!r} with loop.rate continuous"
        )
    steps = delay / period
    if abs(steps - round(steps)) > WHOLE * max(steps, 1.0) or round(steps) < 1:
        raise ConfigError(
            f"loop.{name}: must be a whole number of loop.period ({period:g} s), got {delay!r} "
            f"({steps:.6g} periods)"
        )
    return int(round(steps))


def effort_limits(config, team=None) -> np.ndarray | None:
    """The joints' effort limits (N m) the loop saturates at, None where it does not."""
    loop = config.loop
    if loop.saturation == "given":
        return np.array(loop.effort_limits, float)
    if loop.saturation == "urdf":
        team = config.team() if team is None else team
        if not has_model_files(team):
            return None
        limits = joint_limits(team)[1]
        return limits if np.isfinite(limits).any() else None
    return None


def loop_friction(config, team=None) -> tuple[np.ndarray, np.ndarray]:
    """(viscous, Coulomb) joint friction of the true plant that the loop adds (0 for none)."""
    loop = config.loop
    if loop.friction == "given":
        return np.array(loop.friction_viscous, float), np.array(loop.friction_coulomb, float)
    team = config.team() if team is None else team
    if loop.friction == "urdf":
        return joint_friction(team)
    n = team.sizes.joints
    return np.zeros(n), np.zeros(n)


def loop_plan(config, team=None) -> LoopPlan:
    """The config's loop resolved for its team (config validated: check_loop has passed)."""
    loop = config.loop
    team = config.team() if team is None else team
    viscous, coulomb = loop_friction(config, team)
    period = float(loop.period) if loop.sampled else None
    return LoopPlan(
        period=period or 0.0,
        measurement_steps=delay_steps("measurement_delay", loop.measurement_delay, period),
        actuation_steps=delay_steps("actuation_delay", loop.actuation_delay, period),
        effort_limits=effort_limits(config, team),
        counts=int(loop.encoder_counts) if loop.quantization == "encoder" else 0,
        force_noise=float(loop.force_noise),
        force_bias=np.array(loop.force_bias, float),
        viscous=viscous,
        coulomb=coulomb,
        anti_windup=loop.anti_windup == "freeze",
    )


def explicit_force_law(config) -> bool:
    """Whether the controller applies its force law on a measured lambda (a force sensor or a
    sampled loop) rather than through the plant's implicit force loop (the paper's)."""
    return config.force_sensor.time_constant > 0 or config.loop.sampled


def check_loop(config, team) -> None:
    """The loop section's checks that involve more than one field; ConfigError names the
    field, the value and what is allowed."""
    loop, n = config.loop, team.sizes.joints
    duration = config.simulation.trial_duration
    if not math.isfinite(loop.period) or loop.period > duration:
        raise ConfigError(
            f"loop.period: must be in (0, {duration:g}] s (simulation.trial_duration), got "
            f"{loop.period!r}"
        )
    period = loop.period if loop.sampled else None
    for name in ("measurement_delay", "actuation_delay"):
        steps = delay_steps(name, getattr(loop, name), period)
        if steps * loop.period > duration:
            raise ConfigError(
                f"loop.{name}: must be at most simulation.trial_duration ({duration:g} s), "
                f"got {getattr(loop, name)!r}"
            )
    if loop.saturation == "given":
        if len(loop.effort_limits) != n:
            raise ConfigError(
                f"loop.effort_limits: must have {n} values (one per joint, N m, each > 0) with "
                f"loop.saturation: given, got {len(loop.effort_limits)} ({loop.effort_limits!r})"
            )
    elif loop.effort_limits:
        raise ConfigError(
            f"loop.effort_limits: only used with loop.saturation: given (it is "
            f"{loop.saturation!r}), got {loop.effort_limits!r}"
        )
    if loop.friction != "given" and (any(loop.friction_viscous) or any(loop.friction_coulomb)):
        raise ConfigError(
            f"loop.friction_viscous / friction_coulomb: only used with loop.friction: given (it "
            f"is {loop.friction!r})"
        )
    if loop.quantization == "none" and loop.encoder_counts != 131072:
        raise ConfigError(
            f"loop.encoder_counts: only used with loop.quantization: encoder (it is 'none'), "
            f"got {loop.encoder_counts!r}"
        )
    kf = max(config.gains.kf, default=0.0)
    if loop.sampled and config.force_sensor.time_constant == 0 and kf >= 1:
        # the force law on the raw sampled force: force_loop_radius is Kf^(1 / (D + 1)) >= 1
        # for any delay D (docs/LOOP.md), an unstable loop by construction
        raise ConfigError(
            "force_sensor.time_constant: a sampled loop closes the force law on the sampled "
            f"force, and with no sensor filter (0) it is unstable for Kf >= 1 (largest "
            f"gains.kf {kf:g}); set force_sensor.time_constant > 0 (e.g. 0.03) or every "
            "gains.kf < 1"
        )
    if not explicit_force_law(config):
        for name, given in (
            ("saturation", loop.saturation != "none"),
            ("force_noise", loop.force_noise > 0),
            ("force_bias", any(loop.force_bias)),
        ):
            if given:
                raise ConfigError(
                    f"loop.{name}: needs the force law on a measured force, but the paper's "
                    "force loop is closed inside the plant: set loop.rate: sampled or "
                    "force_sensor.time_constant > 0"
                )


def force_loop_radius(config) -> float:
    """The spectral radius of the sampled force loop's linear model (< 1: stable;
    docs/LOOP.md). With the force law tau = tau_0 - G lambda_m on the measured lambda_m,
    the plant's force answers the torque at once, lambda_k = c - Kf s_(k-D), where s is the
    force sensor's output (a first-order filter of time constant tf: e = exp(-T / tf), 0 for
    none) and D the loop's delay in periods (measurement + actuation). Sampled every T, s
    obeys s_(k+1) = e s_k + (1 - e) lambda_k: the characteristic polynomial is
    z^(D+1) - e z^D + (1 - e) Kf, with Kf the largest force gain. Nan for a continuous loop."""
    if not config.loop.sampled:
        return float("nan")
    plan = loop_plan(config)
    tf = config.force_sensor.time_constant
    e = math.exp(-plan.period / tf) if tf > 0 else 0.0
    delay = plan.measurement_steps + plan.actuation_steps
    poly = np.zeros(delay + 2)
    poly[0], poly[1] = 1.0, -e
    poly[-1] += (1.0 - e) * max(config.gains.kf)
    return float(np.abs(np.roots(poly)).max())
