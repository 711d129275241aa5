"""Your own compensator in the loop: the contract a system in the compensator's place meets,
and how it gets there.

The compensator's place (Figure 1): the controller adds the compensator's output ``v`` to its
outer loop (eq. 6) and computes the control error ``delta_v`` = eta - v (eq. 7) from measured
signals. Any Drake system can sit there:

.. pydrake_system::

    name: YourCompensator
    input_ports:
    - state (optional)
    - acceleration (optional)
    - delta_v (optional)
    - reference (optional)
    - force (optional)
    output_ports:
    - v
    - weights (optional)

Declare only the inputs you read; each declared one is connected by name. Sizes come from the
system (`config.team().sizes`: n joints, m closure constraints, k = n - m independent joints;
the paper's pair: n = 5, m = 3, k = 2):

- ``state`` (2 n): the measured (q, qdot), rad and rad/s, in joint order (the paper's:
  q11, q12, q13, q21, q22, then their rates); q2 = q[team.independent] (the paper's q[3:5]).
- ``acceleration`` (k): q2ddot, rad/s^2, as `network.acceleration_input` says: the Kalman
  estimate (estimated) or the desired one (desired).
- ``delta_v`` (n): the control error of eq. (7), rad/s^2, in "x order": the m dependent
  joints first (team.dependent), then the k independent ones (mm_drake.chain.closed_chain).
- ``reference`` (3 k + m): the desired task, laid out as mm_drake.core.layout.reference_layout:
  q2^d, q2dot^d, q2ddot^d, lambda^d (the paper's 9 entries: 2, 2, 2, 3).
- ``force`` (m): the measured internal forces lambda, N (N m), as the controller reads them
  (the force sensor's output where there is one; the plant's lambda otherwise).
- ``v`` (n, required): rad/s^2, in x order as delta_v. It must not depend directly on
  ``delta_v`` (delta_v depends on v: an algebraic loop, which the builder refuses). Declare
  ``prerequisites_of_calc`` on v (Drake otherwise assumes it reads every input), or make v a
  state output (``DeclareStateOutputPort``).
- ``weights`` (any size, optional): logged with the trial (logs/trial_NNNN.npz, key weights).

The trials. One Simulator runs every trial; before each, time is set to 0 and the plant,
estimator and force sensor are reset. The compensator's context is not reset: its state carries
over from trial to trial, which is how a learning law learns. Hooks the runner calls when the
system has them:

- ``end_trial(context, times, delta_v)``: after each finished trial, with the trial's logged
  times (samples,) and delta_v (n, samples): learning between trials (ILC's update).
- ``learned_state(context) -> 1-D array``: what it has learned, saved after every trial as
  weights/trial_NNNN.npy and measured in trials.csv (weight_norm, max_weight_change).
  Without the hook: its continuous state followed by each discrete state group (empty for a
  system without state: nothing is learned, weight_norm 0).
- ``set_learned_state(context, values)``: restores it (``--resume``, `TrialRunner(config,
  initial_weights=...)`); without the hook the inverse of the default above.

How it gets into the loop:

- from a config: ``network.enabled: false``, ``baseline.kind: custom``, ``baseline.factory:
  "package.module:callable"`` (or ``"path/to/file.py:callable"``, relative to the config file)
  and optional numbers ``baseline.parameters: {gain: 5.0}``; the callable is called with the
  Config as the controller knows it (mm_drake.config.nominal: the nominal model, never the plant's
  true parameters or the scenario's disturbances) and returns the system, so `mm-drake run`
  and `mm-drake sweep` use it;
- from Python: ``build_diagram(config, compensator=...)``, ``TrialRunner(config,
  compensator=...)`` or ``run_experiment(config, out_dir, compensator=...)`` with a system or a
  callable of the config (it then replaces whatever the config names, and the config saved
  with the results says ``baseline.kind: custom``).

A factory is code: importing it runs it. It is imported in one place, when the diagram is
built with it (mm_drake.core.factories.load_factory): `mm-drake run` and `mm-drake sweep` with a
config that names it, and `mm-drake run --resume` of such a run only with ``--trust-factory``
or the ``--config`` that names it (and not when its source changed since the run). `mm-drake
config`, `run --check` (a zero compensator stands in), `sweep --check` and everything that
reads a results directory check its spelling and file and import nothing (docs/TRUST.md).

Worked examples: mm_drake/examples/integral.py (v' = k Delta_v, with state) and
mm_drake/examples/feedback.py (extra PD feedback, without state).
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from ..config.nominal import nominal_config
from ..config.schema import Config
from ..core.checks import ConfigError
from ..core.factories import FROM_PYTHON, error_line, load_factory

# The inputs the loop provides, by name: name -> size from the system's Sizes.
INPUTS = {
    "state": lambda sizes: sizes.state,
    "acceleration": lambda sizes: sizes.independent,
    "delta_v": lambda sizes: sizes.joints,
    "reference": lambda sizes: sizes.reference,
    "force": lambda sizes: sizes.constraints,
}


# baseline.factory of a compensator given from Python, which the config alone cannot rebuild.
def factory_name(compensator) -> str:
    """`baseline.factory` recording a compensator given from Python: 'module:name' when that
    names the very callable, else FROM_PYTHON and what it was."""
    module, name = (
        getattr(compensator, "__module__", None),
        getattr(compensator, "__qualname__", None),
    )
    if callable(compensator) and not _is_system(compensator) and module and name:
        text = f"{module}:{name}"
        try:
            if module != "__main__" and load_factory(text) is compensator:
                return text
        except ConfigError:
            pass
    what = type(compensator).__name__ if _is_system(compensator) else repr(compensator)
    return f"{FROM_PYTHON} {what} (given from Python; this config cannot rebuild it)"


def with_compensator(config: Config, compensator) -> Config:
    """The config that describes a run with `compensator` (given from Python) in the
    compensator's place: the network off, baseline.kind custom, the factory recorded; `config`
    itself when it says so already (or without a compensator). Not validated: the caller's
    entry point validates the config it runs."""
    if compensator is None:
        return config
    factory = factory_name(compensator)
    b = config.baseline
    if b.kind == "custom" and b.factory == factory and not config.network.enabled:
        return config
    baseline = dc.replace(config.baseline, kind="custom", factory=factory)
    network = dc.replace(config.network, enabled=False)
    return dc.replace(config, network=network, baseline=baseline)


def _is_system(value) -> bool:
    from pydrake.systems.framework import System

    return isinstance(value, System)


def make_custom(config: Config, compensator=None):
    """The system of a custom compensator: `compensator` (a system, or a callable of the
    config), else the config's baseline.factory called with the config; checked against the
    contract. ConfigError names what is wrong."""
    if compensator is None and config.baseline.isolated:
        from .isolated import IsolatedLaw, LawFailure

        try:
            return IsolatedLaw(config)
        except LawFailure as error:
            raise ConfigError(f"baseline.factory: {error.reason}") from None
    if compensator is None:
        text = config.baseline.factory
        if text.startswith(FROM_PYTHON):
            raise ConfigError(
                f"baseline.factory: {text!r}: this compensator was given from "
                "Python (build_diagram(config, compensator=...)); give it again, "
                "or name a factory 'package.module:callable'"
            )
        compensator, what = load_factory(text), repr(text)
    else:
        what = "the compensator given"
    system = compensator
    if not _is_system(system):
        try:
            system = compensator(nominal_config(config))  # never the true parameters
        except Exception as error:
            raise ConfigError(f"baseline.factory: {what} raised {error_line(error)}") from None
        if not _is_system(system):
            raise ConfigError(
                f"baseline.factory: {what} returned a {type(system).__name__}, not a Drake system"
            )
    check_compensator(system, config.team().sizes)
    return system


def check_compensator(system, sizes) -> None:
    """The ports of a system in the compensator's place against the contract."""
    name = system.get_name() or type(system).__name__
    if not system.HasOutputPort("v"):
        outputs = [system.get_output_port(i).get_name() for i in range(system.num_output_ports())]
        raise ConfigError(
            f"compensator {name}: needs an output port 'v' ({sizes.joints} values), has {outputs}"
        )
    _check_vector_port(system.GetOutputPort("v"), sizes.joints, name)
    for index in range(system.num_input_ports()):
        port = system.get_input_port(index)
        if port.get_name() not in INPUTS:
            raise ConfigError(
                f"compensator {name}: input port {port.get_name()!r} is not one "
                f"the loop provides ({', '.join(INPUTS)})"
            )
        _check_vector_port(port, INPUTS[port.get_name()](sizes), name)


def _check_vector_port(port, size: int, name: str) -> None:
    from pydrake.systems.framework import PortDataType

    if port.get_data_type() != PortDataType.kVectorValued or port.size() != size:
        shown = (
            f"{port.size()} values"
            if port.get_data_type() == PortDataType.kVectorValued
            else "an abstract value"
        )
        raise ConfigError(
            f"compensator {name}: port {port.get_name()!r} must be a vector of "
            f"{size} values for this system, has {shown}"
        )


# ---------------------------------------------------------------- what it has learned


def learned_state(system, context) -> np.ndarray:
    """The system's `learned_state` hook, else its continuous state then each discrete group."""
    if hasattr(system, "learned_state"):
        return np.asarray(system.learned_state(context), dtype=float).reshape(-1)
    parts = [context.get_continuous_state_vector().CopyToVector()]
    parts += [
        context.get_discrete_state(i).CopyToVector()
        for i in range(context.num_discrete_state_groups())
    ]
    return np.concatenate(parts)


def set_learned_state(system, context, values) -> None:
    """The inverse of `learned_state`."""
    values = np.asarray(values, dtype=float).reshape(-1)
    if hasattr(system, "set_learned_state"):
        system.set_learned_state(context, values)
        return
    sizes = [context.num_continuous_states()] + [
        context.get_discrete_state(i).size() for i in range(context.num_discrete_state_groups())
    ]
    if len(values) != sum(sizes):
        raise ValueError(f"the compensator's state has {sum(sizes)} values, got {len(values)}")
    start = sizes[0]
    if start:
        context.SetContinuousState(values[:start])
    for group, size in enumerate(sizes[1:]):
        context.SetDiscreteState(group, values[start : start + size])
        start += size


# ---------------------------------------------------------------- --check's stand-in


def stand_in(sizes):
    """A system meeting the contract with v = 0 (no inputs, no state): what `run --check`
    builds in the place of a factory's compensator, which it does not import (its code would
    run; docs/TRUST.md)."""
    from pydrake.systems.framework import BasicVector, LeafSystem

    class StandIn(LeafSystem):
        def __init__(self):
            super().__init__()
            self.DeclareVectorOutputPort(
                "v", BasicVector(sizes.joints), lambda context, out: out.SetZero()
            )

    system = StandIn()
    system.set_name("stand-in for the factory (not imported by --check)")
    return system
