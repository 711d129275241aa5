"""The experiment's configuration: dataclasses loaded from YAML with Drake's `yaml_load_typed`,
named configs shipped in mm_drake/configs/, `key.path=value` overrides.

A config is built in layers, each loaded by `yaml_load_typed` onto the one before (its
`defaults`): the dataclass defaults (`Config()`, which are the paper's literal settings, the
named config `paper`), the file's base and its bases in turn (`base: NAME_OR_PATH`, a named
config or a YAML file relative to the file naming it), the file, then every `--set
key.path=value`. A file without `base:` starts from the defaults, i.e. from `paper`: the CLI,
`load_config` and `Config()` agree. Each layer's keys and value types are checked first, so
that a mistake is one line naming the field, the value and what is allowed. `yaml_load_typed`
assigns fields after constructing the defaults (a `__post_init__` sees only the defaults), so
every config is validated after loading (`Config.validate`): the ranges and sizes are declared
next to each field (`setting(...)`), the checks that involve several fields are in
`_check_consistency`. `validate` returns the resolved config, frozen: it is checked once, at
the entry point (load_config, or build_diagram, TrialRunner and run_experiment for a Config
made in Python), and what flows down is not checked again (an equal config validated before in
the process returns at once; the desired path's 201 poses are checked once per path).

The simulator's settings are Drake's own `SimulatorConfig` (`simulation.simulator`);
`simulation.step` and `simulation.integration_scheme` are accepted as aliases of its
`max_step_size` and `integration_scheme`.
"""

# No `from __future__ import annotations`: Drake's yaml_load_typed reads the field types.
import copy
import dataclasses as dc
import pathlib
import typing

import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.systems.analysis import GetIntegrationSchemes, SimulatorConfig

from ..core.checks import (
    ConfigError,
    ShapeRules,
    check_number,
    check_shape,
    read_yaml,
    read_yaml_file,
)
from ..core.factories import FROM_PYTHON, check_factory, factory_file
from ..paper.table_i import TABLE_I_ESTIMATED, TABLE_I_TRUE, ModelParameters

CONFIG_DIR = pathlib.Path(__file__).parents[1] / "configs"

# Where each explicit scheme is stable on the negative real axis (|h p| for a pole p): the
# force-sensor pole -(1 + Kf)/tf must lie inside at the fixed step.
REAL_STABILITY_LIMIT = {
    "runge_kutta2": 2.0,
    "runge_kutta3": 2.51,
    "runge_kutta5": 3.3,
    "explicit_euler": 2.0,
    "semi_explicit_euler": 2.0,
}


def setting(
    default,
    *,
    unit: str = "",
    doc: str = "",
    low=None,
    high=None,
    low_open: bool = False,
    high_open: bool = False,
    size=None,
    choices=None,
):
    """A config field with its unit, meaning and allowed values, checked by `Config.validate`:
    numbers (each entry of a list) in [low, high] (open ends with low_open / high_open), lists of
    `size` entries (an int, or the name of a size of the system: joints, constraints,
    independent; or layers, the network's), strings among `choices`."""
    metadata = dict(
        unit=unit,
        doc=doc,
        low=low,
        high=high,
        low_open=low_open,
        high_open=high_open,
        size=size,
        choices=choices,
    )
    if isinstance(default, (list, dict)):
        return dc.field(default_factory=lambda: copy.deepcopy(default), metadata=metadata)
    return dc.field(default=default, metadata=metadata)


# ---------------------------------------------------------------- the sections


class _Section:
    """A config section that `Config.validate` freezes: assigning a field of a validated config
    raises (it is what the diagram, the runner and the results were made from). A copy
    (dataclasses.replace, copy.deepcopy, pickle) is a new config, not validated, to change."""

    def __setattr__(self, name, value):
        if self.__dict__.get("_frozen"):
            raise dc.FrozenInstanceError(
                f"cannot assign {type(self).__name__}.{name}: a validated config is frozen; "
                "make a changed one with dataclasses.replace(...) or "
                "load_config(NAME, ['KEY.PATH=VALUE'])"
            )
        object.__setattr__(self, name, value)

    def __getstate__(self):
        state = dict(self.__dict__)
        state.pop("_frozen", None)
        return state

    def _freeze(self) -> None:
        for field in dc.fields(self):
            value = getattr(self, field.name)
            if isinstance(value, _Section):
                value._freeze()
        object.__setattr__(self, "_frozen", True)


@dc.dataclass
class ParameterConfig(_Section):
    """c1..c6 of the 3-link arm and c4..c6 of the 2-link arm (Table I)."""

    three_link: list[float] = setting(
        TABLE_I_TRUE.as_lists()[0], unit="kg m^2", size=6, doc="c1..c6 of robot 1 (Appendix G)"
    )
    two_link: list[float] = setting(
        TABLE_I_TRUE.as_lists()[1], unit="kg m^2", size=3, doc="c4..c6 of robot 2 (Appendix G)"
    )

    def build(self) -> ModelParameters:
        return ModelParameters.from_lists(self.three_link, self.two_link)


def _estimated() -> ParameterConfig:
    three, two = TABLE_I_ESTIMATED.as_lists()
    return ParameterConfig(three_link=three, two_link=two)


@dc.dataclass
class GainConfig(_Section):
    """The gains of eq. (6)."""

    kp: list[float] = setting(
        [50.0, 50.0], unit="1/s^2", low=0, low_open=True, size="independent", doc="Kp on q2"
    )
    kv: list[float] = setting(
        [10.0, 20.0], unit="1/s", low=0, low_open=True, size="independent", doc="Kv on q2dot"
    )
    kf: list[float] = setting(
        [10.0, 10.0, 10.0], low=0, size="constraints", doc="Kf on the force error (dimensionless)"
    )


@dc.dataclass
class TrajectoryConfig(_Section):
    """The desired task: third-order exponentials (section 6)."""

    alpha: float = setting(
        5.0, unit="1/s", low=0, high=1e3, low_open=True, doc="rate of the exponentials"
    )
    q2_initial_deg: list[float] = setting(
        [90.0, 30.0], unit="deg", low=-360, high=360, size="independent", doc="q2 at t = 0"
    )
    q2_final_deg: list[float] = setting(
        [70.0, 60.0], unit="deg", low=-360, high=360, size="independent", doc="q2 as t -> infinity"
    )
    object_initial_xyz: list[float] = setting(
        [],
        unit="m",
        low=-100,
        high=100,
        doc="the held object's frame at t = 0 (spatial teams; 3 values or none): sets "
        "q2_initial_deg by mm-drake pose's solver, the closed pose nearest the description's "
        "start_deg (any q2_initial_deg given is replaced); none: q2_initial_deg as given",
    )
    object_initial_rpy_deg: list[float] = setting(
        [],
        unit="deg",
        low=-360,
        high=360,
        doc="its roll, pitch, yaw about the world's x, y, z (3 values; none: 0 0 0)",
    )
    object_final_xyz: list[float] = setting(
        [],
        unit="m",
        low=-100,
        high=100,
        doc="the held object's frame as t -> infinity (spatial teams; 3 values or none): sets "
        "q2_final_deg, the closed pose nearest the start's; none: q2_final_deg as given",
    )
    object_final_rpy_deg: list[float] = setting(
        [], unit="deg", low=-360, high=360, doc="its roll, pitch, yaw (3 values; none: 0 0 0)"
    )
    lambda_initial: list[float] = setting(
        [0.0, 0.0, 0.0],
        unit="N, N, N m",
        low=-1e4,
        high=1e4,
        size="constraints",
        doc="lambda^d at t = 0",
    )
    lambda_final: list[float] = setting(
        [5.0, 0.0, 0.0],
        unit="N, N, N m",
        low=-1e4,
        high=1e4,
        size="constraints",
        doc="lambda^d as t -> infinity",
    )


@dc.dataclass
class TasksConfig(_Section):
    """The task of each trial (mm_drake.config.tasks): fixed, the trajectory section's task in
    every trial (the paper); or family, a task drawn per trial by seed around it: the goal,
    via-points (pick, carry, place), the speed, the squeeze force and the payload. The last
    `held_out` trials run tasks held out of training, with learning frozen."""

    kind: str = setting(
        "fixed",
        choices=("fixed", "family"),
        doc="fixed: every trial runs the trajectory section's task; family: each trial's task "
        "is drawn (reproducibly, by tasks.seed) from the ranges below",
    )
    seed: int = setting(0, low=0, high=2**31 - 1, doc="seed of the task draws")
    train_tasks: int = setting(
        0,
        unit="tasks",
        low=0,
        high=100000,
        doc="family: how many training tasks are drawn and run in turn (trial p runs task "
        "((p - 1) mod N) + 1); 0: a new task every training trial",
    )
    held_out: int = setting(
        0,
        unit="trials",
        low=0,
        high=100000,
        doc="family: the last held_out trials run tasks drawn apart from the training tasks, "
        "with learning frozen (the compensator's state fixed at the end of training)",
    )
    goal_offset_deg: list[float] = setting(
        [0.0, 0.0],
        unit="deg",
        low=-360,
        high=360,
        size=2,
        doc="[low, high]: each independent joint's goal is trajectory.q2_final_deg (or a pose "
        "of goals_deg) plus an offset drawn uniformly from this range",
    )
    goals_deg: list[float] = setting(
        [],
        unit="deg",
        low=-360,
        high=360,
        doc="a list of goal poses, k values each (k independent joints), laid end to end; "
        "each task's goal is one of them, drawn uniformly; none: trajectory.q2_final_deg",
    )
    via_points: int = setting(
        0,
        low=0,
        high=3,
        doc="poses the path passes on its way to the goal (pick, carry, place: 1 or 2); "
        "segment j of via_points + 1 starts at j T / (via_points + 1), T the trial's length",
    )
    via_offset_deg: list[float] = setting(
        [0.0, 0.0],
        unit="deg",
        low=-360,
        high=360,
        size=2,
        doc="[low, high]: via-point i is the point i / (via_points + 1) of the way from the "
        "start to the goal, each joint offset by a draw from this range",
    )
    alpha_scale: list[float] = setting(
        [1.0, 1.0],
        low=0,
        high=100,
        low_open=True,
        size=2,
        doc="[low, high]: the task's speed is trajectory.alpha times a draw from this range",
    )
    lambda_scale: list[float] = setting(
        [1.0, 1.0],
        low=-100,
        high=100,
        size=2,
        doc="[low, high]: the task's lambda^d as t -> infinity is trajectory.lambda_final "
        "times a draw from this range",
    )
    payload_kg: list[float] = setting(
        [0.0, 0.0],
        unit="kg",
        low=0,
        high=100,
        size=2,
        doc="[low, high]: a point mass at the held object drawn from this range (added to "
        "the scenario's payload)",
    )
    held_out_widen: float = setting(
        1.0,
        low=1,
        high=100,
        doc="the held-out tasks' ranges are the training ranges widened about their centres "
        "by this factor (1: the same family)",
    )
    singular_margin: float = setting(
        0.5,
        low=0,
        high=10,
        doc="a draw is refused where its path comes closer to a singular pose than this "
        "times the trajectory section's task does: of the chain (the smallest singular value "
        "of the dependent joints' block J1 of the constraint Jacobian) or of the controller's "
        "model (the least |eigenvalue| of eq. 3's M~, which eq. 7 inverts; its number of "
        "negative eigenvalues must not change along the path)",
    )
    attempts: int = setting(
        50,
        low=1,
        high=10000,
        doc="draws tried per task before the task is refused as infeasible (unreachable, "
        "singular, outside the joint or effort limits)",
    )


@dc.dataclass
class LoopConfig(_Section):
    """The real control loop (mm_drake.config.loop, docs/LOOP.md): a sampled controller,
    delays, torque saturation, quantized encoders, a biased force sensor and joint friction in
    the true plant. Every default is the paper's ideal, continuous loop."""

    rate: str = setting(
        "continuous",
        choices=("continuous", "sampled"),
        doc="continuous: the controller and the network run in continuous time (the paper); "
        "sampled: the controller, the compensator's output and the sensors are sampled every "
        "loop.period with ZeroOrderHold, and eq. 16 is stepped at the samples (docs/LOOP.md)",
    )
    period: float = setting(
        0.001,
        unit="s",
        low=0,
        low_open=True,
        doc="with rate: sampled, the controller's sample period (at most the trial's duration)",
    )
    measurement_delay: float = setting(
        0.0,
        unit="s",
        low=0,
        doc="with rate: sampled, the sensors' delay (DiscreteTimeDelay): a whole number of periods",
    )
    actuation_delay: float = setting(
        0.0,
        unit="s",
        low=0,
        doc="with rate: sampled, from a sample to its torque at the joints (a ZeroOrderHold of "
        "one period, a DiscreteTimeDelay beyond): a whole number of periods",
    )
    saturation: str = setting(
        "none",
        choices=("none", "urdf", "given"),
        doc="torque saturation (Saturation): none; urdf, the model files' effort limits "
        "(a team whose files give none is not limited: the paper's pair); given, "
        "loop.effort_limits",
    )
    effort_limits: list[float] = setting(
        [],
        unit="N m",
        low=0,
        low_open=True,
        doc="with saturation: given, the limit of each joint (n values)",
    )
    anti_windup: str = setting(
        "freeze",
        choices=("freeze", "none"),
        doc="freeze: the network's learning (eq. 16) holds still while any joint's torque is "
        "at its limit; none: it learns on",
    )
    quantization: str = setting(
        "none",
        choices=("none", "encoder"),
        doc="encoder: each measured joint angle is rounded to the encoder's count",
    )
    encoder_counts: int = setting(
        131072, unit="counts/rev", low=2, high=2**40, doc="the encoder's counts per revolution"
    )
    force_noise: float = setting(
        0.0, unit="N (N m)", low=0, high=100, doc="std of the force sensor's white noise"
    )
    force_bias: list[float] = setting(
        [0.0, 0.0, 0.0],
        unit="N (N m)",
        low=-1e3,
        high=1e3,
        size="constraints",
        doc="the force sensor's constant bias, per entry of lambda",
    )
    friction: str = setting(
        "none",
        choices=("none", "urdf", "given"),
        doc="joint friction in the true plant (never in the controller's model): none; urdf, "
        "each joint's <dynamics damping friction> (viscous N m s/rad, Coulomb N m); given, "
        "loop.friction_viscous and loop.friction_coulomb",
    )
    friction_viscous: list[float] = setting(
        [0.0] * 5,
        unit="N m s/rad",
        low=0,
        high=100,
        size="joints",
        doc="with friction: given, viscous friction per joint",
    )
    friction_coulomb: list[float] = setting(
        [0.0] * 5,
        unit="N m",
        low=0,
        high=100,
        size="joints",
        doc="with friction: given, Coulomb friction per joint",
    )

    @property
    def sampled(self) -> bool:
        return self.rate == "sampled"


@dc.dataclass
class EstimatorConfig(_Section):
    """The acceleration estimator (mm_drake.systems.estimator)."""

    kind: str = setting(
        "kalman",
        choices=("kalman", "exact"),
        doc="kalman: Kalman-filtered velocities (the paper); exact: the plant's "
        "true acceleration (only without a compensator: with one it closes "
        "an algebraic loop)",
    )
    bandwidth: float = setting(
        100.0,
        unit="rad/s",
        low=0,
        high=1e4,
        low_open=True,
        doc="radius of the filter's Butterworth poles",
    )


@dc.dataclass
class ForceSensorConfig(_Section):
    """The force measurement."""

    time_constant: float = setting(
        0.0,
        unit="s",
        low=0,
        high=10,
        doc="0: the force loop is closed exactly inside the plant "
        "(the paper); > 0: a first-order force sensor",
    )


@dc.dataclass
class NetworkConfig(_Section):
    """The compensator network (section 4): 6 inputs -> hidden_sizes -> 5 outputs, g = c tanh."""

    enabled: bool = setting(True, doc="the network in the compensator's place")
    hidden_sizes: list[int] = setting(
        [20, 20], low=1, high=1024, doc="widths of the hidden layers (1 to 4 layers)"
    )
    hidden_scale: float = setting(
        1.0, low=0, high=1e3, low_open=True, doc="c of the hidden layers' c tanh"
    )
    output_scale: list[float] = setting(
        [30.0, 25.0, 5.0, 30.0, 25.0],
        unit="rad/s^2",
        low=0,
        high=1e4,
        low_open=True,
        size="joints",
        doc="c of the output layer's c tanh",
    )
    biases: bool = setting(False, doc="biases in every layer (starting at 0)")
    learning_rate: float = setting(5e-5, low=0, high=1.0, doc="lambda_n of eq. (16)")
    init: str = setting(
        "uniform",
        choices=("uniform", "glorot"),
        doc="uniform: each layer U(-s, s); glorot: s times the Glorot-uniform bound of the layer",
    )
    init_scale: list[float] = setting(
        [1e-5, 1e-5, 1e-5], low=0, high=1e3, size="layers", doc="s of each layer's initial weights"
    )
    normalize_inputs: bool = setting(
        False,
        doc="centre and scale each input by its mid-point and half-range over the desired task",
    )
    acceleration_input: str = setting(
        "estimated", choices=("estimated", "desired"), doc="the acceleration the network reads"
    )
    update: str = setting(
        "continuous",
        choices=("continuous", "per_trial"),
        doc="continuous: eq. (16), the weights learn during the trial (the "
        "paper); per_trial: the rate accumulates during the trial and is "
        "applied at its end (Theorem 2's proof)",
    )
    seed: int = setting(0, low=0, high=2**32 - 1, doc="seed of the initial weights")
    # Robust modifications of eq. (16) (mm_drake.chain.learning_law); each default is off.
    leakage: float = setting(
        0.0,
        unit="1/s",
        low=0,
        high=1e3,
        doc="sigma of the sigma-modification (Ioannou): the rate gets "
        "- sigma (Theta - Theta_ref); 0: off",
    )
    e_modification: float = setting(
        0.0,
        unit="s^2/rad",
        low=0,
        high=1e3,
        doc="kappa of the e-modification (Narendra and "
        "Annaswamy): the rate gets - lambda_p kappa "
        "|Delta_v| (Theta - Theta_ref); 0: off",
    )
    leakage_target: str = setting(
        "zero",
        choices=("zero", "initial"),
        doc="Theta_ref of both leakage terms and of the projection: 0, or the initial weights",
    )
    dead_zone: float = setting(
        0.0,
        unit="rad/s^2",
        low=0,
        high=1e3,
        doc="d of the continuous dead zone: eq. (16) reads Delta_v "
        "(1 - d / |Delta_v|) where |Delta_v| > d, else 0; 0: off",
    )
    weight_bound: float = setting(
        0.0, low=0, high=1e6, doc="M of the projection that keeps |Theta - Theta_ref| <= M; 0: off"
    )
    rate_schedule: str = setting(
        "constant",
        choices=("constant", "harmonic", "exponential"),
        doc="lambda_p across trials: constant lambda_n; harmonic "
        "lambda_n / (1 + (p - 1) / n); exponential "
        "lambda_n 2^(-(p - 1) / n), n = rate_trials",
    )
    rate_trials: float = setting(
        50.0, unit="trials", low=0, high=1e6, low_open=True, doc="n of the schedule"
    )
    layer_rates: list[float] = setting(
        [],
        low=0,
        high=1e6,
        doc="per layer, a factor on lambda_p in the gradient "
        "term (from the input layer to the output layer); "
        "empty: 1 for every layer (eq. 16)",
    )
    preconditioner: str = setting(
        "none",
        choices=("none", "probe", "probe_time"),
        doc="P of the rate lambda_p (dv/dTheta)^T P Delta_v: none "
        "(P = I, eq. 16); probe: -D^T, D = d(Delta_v)/dv "
        "measured by constant-v probes of the closed loop "
        "(mm_drake.experiment.sensitivity) averaged over the trial; "
        "probe_time: -D(t)^T along the trial",
    )


@dc.dataclass
class BaselineConfig(_Section):
    """Another compensator in the network's place (needs network.enabled: false)."""

    kind: str = setting(
        "none",
        choices=("none", "ilc", "adaptive", "custom"),
        doc="none: the network section decides; ilc: iterative learning "
        "control (mm_drake.systems.ilc); adaptive: Lewis's adaptive network "
        "(mm_drake.systems.adaptive); custom: your own system, made by "
        "baseline.factory (mm_drake.systems.custom)",
    )
    factory: str = setting(
        "",
        doc="with kind custom: 'package.module:callable' or "
        "'path/to/file.py:callable' (relative to the config file "
        "naming it), called with the config, returning the Drake "
        "system in the compensator's place (mm_drake.systems.custom)",
    )
    parameters: dict[str, float] = setting(
        {},
        doc="with kind custom: named numbers for the "
        "factory (config.baseline.parameters), e.g. "
        "{gain: 5.0}; settable with --set "
        "baseline.parameters.gain=10",
    )
    isolated: bool = setting(
        False,
        doc="with kind custom: run the law in a process of its own, sandboxed, sampled every "
        "exchange_period (mm_drake.systems.isolated; mm-drake bench sets it for every law "
        "named on its command line)",
    )
    exchange_period: float = setting(
        0.001,
        unit="s",
        low=0,
        high=1,
        low_open=True,
        doc="with isolated: the law's sample period in a continuous loop (a sampled loop "
        "uses loop.period)",
    )
    law_timeout: float = setting(
        120.0,
        unit="s",
        low=0,
        high=86400,
        low_open=True,
        doc="with isolated: the seconds a law may take within one trial before it is stopped "
        "as failed",
    )
    ilc_gain: float = setting(0.5, low=0, high=2, high_open=True, doc="gamma of the ILC update")
    ilc_window: int = setting(
        5, unit="samples", low=1, high=401, doc="length of the ILC's centred moving average"
    )
    adaptive_hidden: int = setting(20, low=1, high=1024, doc="hidden units of Lewis's network")
    adaptive_F: float = setting(0.5, low=0, high=1e3, doc="F of Lewis's tuning law")
    adaptive_G: float = setting(0.5, low=0, high=1e3, doc="G of Lewis's tuning law")
    adaptive_kappa: float = setting(0.01, low=0, high=1e3, doc="kappa of the e-modification")
    adaptive_seed: int = setting(0, low=0, high=2**32 - 1, doc="seed of V's initial weights")


@dc.dataclass
class ScenarioConfig(_Section):
    """Robustness scenarios (mm_drake.systems.faults): all zero is the paper's ideal plant."""

    noise_q: float = setting(
        0.0, unit="rad", low=0, high=1, doc="std of the measurement noise on each joint angle"
    )
    noise_qdot: float = setting(
        0.0, unit="rad/s", low=0, high=10, doc="std of the measurement noise on each joint rate"
    )
    noise_lambda: float = setting(
        0.0, unit="N (N m)", low=0, high=100, doc="std of the force noise (needs a force sensor)"
    )
    noise_seed: int = setting(0, low=0, high=2**31 - 1, doc="seed of the noise draws")
    friction_viscous: list[float] = setting(
        [0.0] * 5,
        unit="N m s/rad",
        low=0,
        high=100,
        size="joints",
        doc="viscous friction per joint",
    )
    friction_coulomb: list[float] = setting(
        [0.0] * 5, unit="N m", low=0, high=100, size="joints", doc="Coulomb friction per joint"
    )
    friction_growth: float = setting(
        0.0, unit="1/trial", low=0, high=10, doc="coefficients x (1 + growth (p - 1)) at trial p"
    )
    payload_mass: float = setting(
        0.0, unit="kg", low=0, high=100, doc="a point mass at the common tip"
    )
    payload_trial: int = setting(
        0, low=0, high=100000, doc="first trial with the payload (0: none)"
    )
    mass_scale: float = setting(
        1.0,
        low=0.1,
        high=10,
        doc="the true plant's masses and inertias (every link's and the object's) times this; "
        "a bench's hidden plant draws it (mm_drake.experiment.hidden)",
    )
    base_payload: float = setting(
        0.0, unit="kg", low=0, high=100, doc="a point mass at the held object in every trial"
    )
    base_viscous: list[float] = setting(
        [0.0] * 5,
        unit="N m s/rad",
        low=0,
        high=100,
        size="joints",
        doc="viscous friction per joint in every trial (not grown by friction_growth)",
    )
    initial_offset_deg: list[float] = setting(
        [0.0, 0.0],
        unit="deg",
        low=-20,
        high=20,
        size="independent",
        doc="the plant starts at q2^d(0) + offset",
    )


def _default_simulator() -> SimulatorConfig:
    # RK3 at the paper's 5 ms step (tests/test_accuracy.py: within 1 % of a 0.5 ms step)
    return SimulatorConfig(
        integration_scheme="runge_kutta3",
        max_step_size=0.005,
        use_error_control=False,
    )


@dc.dataclass(eq=False)
class SimulationConfig(_Section):
    """How each trial is simulated and when it is stopped."""

    trial_duration: float = setting(
        2.0, unit="s", low=0, high=1e3, low_open=True, doc="length of a trial"
    )
    simulator: SimulatorConfig = dc.field(
        default_factory=_default_simulator,
        metadata=dict(
            doc="Drake's SimulatorConfig (integration_scheme, max_step_size, "
            "use_error_control, accuracy); start_time stays 0"
        ),
    )
    publish_period: float = setting(
        0.005,
        unit="s",
        low=0,
        low_open=True,
        doc="period of the logs and metrics (<= trial_duration)",
    )
    baumgarte: float = setting(
        20.0, unit="1/s", low=0, high=1e3, doc="the plant's drift stabilisation rate"
    )
    residual_bound: float = setting(
        1e-5,
        unit="m, rad",
        low=0,
        high=1,
        low_open=True,
        doc="the monitor stops a trial above this constraint residual",
    )
    signal_bound: float = setting(
        1e6, low=0, low_open=True, doc="... and when any state or force exceeds this magnitude"
    )

    def __eq__(self, other) -> bool:  # Drake's SimulatorConfig has no ==: compare as YAML
        return isinstance(other, SimulationConfig) and (
            yaml_dump_typed(self) == yaml_dump_typed(other)
        )

    @property
    def step(self) -> float:
        """The fixed (or largest) integration step, s: simulator.max_step_size."""
        return self.simulator.max_step_size

    @property
    def integration_scheme(self) -> str:
        return self.simulator.integration_scheme


# Keys accepted in place of others: simulation.ALIAS -> simulation.simulator.FIELD.
SIMULATION_ALIASES = {"step": "max_step_size", "integration_scheme": "integration_scheme"}
# Fields of Drake's SimulatorConfig that a later drake removed -> the one value it still
# means there: drake 1.58 dropped publish_every_time_step (drake 1.51, on Python 3.11, has it,
# false by default). Where this drake lacks one, a config may still name it with that value
# (as every config and results directory written with drake 1.51 does), and it is dropped.
REMOVED_SIMULATOR_FIELDS = {"publish_every_time_step": False}


@dc.dataclass
class Config(_Section):
    system: str = setting(
        "paper",
        doc="the cooperative system: paper (the pair of section 6 in "
        "Appendix G's closed form), a shipped description "
        "(mm_drake/teams/: paper-generic, three-arms) or a path "
        "to one",
    )
    controller_model: str = setting(
        "nominal",
        choices=("nominal", "exact"),
        doc="the controller's model: nominal (Table I 'Estimated', a "
        "description's nominal) or exact (the plant's own "
        "values)",
    )
    plant_parameters: ParameterConfig = dc.field(default_factory=ParameterConfig)
    controller_parameters: ParameterConfig = dc.field(default_factory=_estimated)
    gains: GainConfig = dc.field(default_factory=GainConfig)
    trajectory: TrajectoryConfig = dc.field(default_factory=TrajectoryConfig)
    estimator: EstimatorConfig = dc.field(default_factory=EstimatorConfig)
    force_sensor: ForceSensorConfig = dc.field(default_factory=ForceSensorConfig)
    network: NetworkConfig = dc.field(default_factory=NetworkConfig)
    baseline: BaselineConfig = dc.field(default_factory=BaselineConfig)
    scenario: ScenarioConfig = dc.field(default_factory=ScenarioConfig)
    tasks: TasksConfig = dc.field(default_factory=TasksConfig)
    loop: LoopConfig = dc.field(default_factory=LoopConfig)
    simulation: SimulationConfig = dc.field(default_factory=SimulationConfig)
    trials: int = setting(250, low=1, high=100000, doc="number of trials")
    keep_logs: list[int] = setting(
        [1, 5, 6, 10, 11], low=1, doc="trials whose full logs are kept (and the last)"
    )

    def validate(self) -> "Config":
        """The resolved config: every field checked against its `setting(...)` and the checks
        of several fields (`_check_consistency`), lists of zeros (none, their default) sized
        to the system, frozen. ConfigError names what is wrong. `self` is not changed: the
        resolved config is `self` (frozen) unless a list was sized, then a new one. The
        checks run once for a config: one validated before in this process (this one, or an
        equal one of the same system, e.g. read back from a results directory) returns at
        once."""
        if not 1 <= len(self.network.hidden_sizes) <= 4:
            raise ConfigError(
                f"network.hidden_sizes: must list 1 to 4 layer sizes, got "
                f"{self.network.hidden_sizes!r}"
            )
        team = self.team()
        sizes = team.sizes
        sizes = {
            "joints": sizes.joints,
            "constraints": sizes.constraints,
            "independent": sizes.independent,
            "layers": len(self.network.hidden_sizes) + 1,
        }
        resolved = _posed(_sized(self, sizes), team)
        key = (id(team), _snapshot(resolved))
        if _VALIDATED.get(key) is not team:
            _check_fields(resolved, "", sizes)
            _check_consistency(resolved, team)
            _remember(_VALIDATED, key, team)
        resolved._freeze()
        return resolved

    @property
    def validated(self) -> bool:
        """Whether this is a resolved config (Config.validate's result, frozen)."""
        return bool(self.__dict__.get("_frozen"))

    def compensator_kind(self) -> str:
        """What sits in the compensator's place: network, ilc, adaptive, custom or none."""
        return "network" if self.network.enabled else self.baseline.kind

    def team(self):
        """The cooperative system (mm_drake.teams.planar.load_team(system))."""
        if not isinstance(self.system, str) or not self.system:
            raise ConfigError(f"system: must name a system or a description, got {self.system!r}")
        from ..teams.planar import load_team

        return load_team(self.system)

    def to_yaml(self) -> str:
        return yaml_dump_typed(self)


# ---------------------------------------------------------------- loading


def named_configs() -> list[str]:
    return sorted(p.stem for p in CONFIG_DIR.glob("*.yaml"))


def config_path(name_or_path: str, relative_to: pathlib.Path | None = None) -> pathlib.Path:
    """The file of a named config or a path to a YAML file (a relative path is taken relative
    to `relative_to`, the folder of the file naming it as its base, when given)."""
    path = pathlib.Path(name_or_path)
    if relative_to is not None and not path.is_absolute():
        near = relative_to / path
        if path.suffix in (".yaml", ".yml") or near.is_file():
            return near
    elif path.suffix in (".yaml", ".yml") or path.is_file():
        return path
    path = CONFIG_DIR / f"{name_or_path}.yaml"
    if not path.exists():
        raise ConfigError(
            f"config: unknown name {name_or_path!r}; named configs are "
            f"{', '.join(named_configs())}, or give a path to a YAML file"
        )
    return path


# How many `base:` links a config may follow (a longer chain is surely a cycle of names).
MAX_BASES = 16


def config_layers(name_or_path: str) -> list[tuple[pathlib.Path, dict]]:
    """The files a config is built from, the deepest base first, each as (path, its fields
    without `base`). Raises ConfigError (unreadable, not YAML, a base cycle)."""
    layers, seen = [], []
    name, relative_to = name_or_path, None
    while True:
        path = config_path(name, relative_to)
        where = str(path)
        if path.resolve() in seen:
            chain = " -> ".join([*(str(p) for p in seen), where])
            raise ConfigError(f"config: base: the bases form a cycle: {chain}")
        seen.append(path.resolve())
        data = read_yaml_file(path, "config")
        if data is None:
            data = {}
        if not isinstance(data, dict):
            raise ConfigError(
                f"config: {where!r} must hold a mapping of fields, got {type(data).__name__}"
            )
        base = data.pop("base", None)
        data.pop("provenance", None)  # a results directory's config.yaml: what it was made from
        layers.append((path, data))
        if base is None:
            return layers[::-1]
        if not isinstance(base, str) or not base.strip():
            raise ConfigError(
                f"{where}: base: must name a config ({', '.join(named_configs())}) "
                f"or a YAML file, got {base!r}"
            )
        if len(layers) > MAX_BASES:
            raise ConfigError(f"config: base: more than {MAX_BASES} bases from {name_or_path!r}")
        name, relative_to = base.strip(), path.parent


def config_origin(name_or_path: str) -> str:
    """Where a config starts, for the first line of a run: e.g. 'mine.yaml <- working <-
    defaults (= paper, the paper's literal settings)'."""
    names = []
    for path, _ in reversed(config_layers(name_or_path)):
        names.append(path.stem if path.parent == CONFIG_DIR else str(path))
    if names[-1] != "paper":
        names.append("defaults (= paper, the paper's literal settings)")
    return " <- ".join(names)


def load_config(
    name_or_path: str = "paper",
    overrides: typing.Sequence[str] = (),
    sized_overrides: typing.Callable | None = None,
) -> Config:
    """A named config (see `named_configs()`) or a YAML file, then `key.path=value` overrides,
    each a layer on the one before, validated (the resolved config: Config.validate). A file
    may name the config it builds on with `base: NAME_OR_PATH` (a named config, or a YAML file
    relative to it); without one it starts from the defaults, `Config()`, which are `paper`.
    `sized_overrides(sizes)`: more overrides, for the system's sizes (those of the config
    with `overrides`), applied before `overrides` (a named scenario's:
    mm_drake.config.scenarios.scenario_overrides). Raises ConfigError."""
    layers = config_layers(name_or_path)
    files = Config()
    for index, (path, data) in enumerate(layers):
        what = "" if index == len(layers) - 1 else f"base {str(path)!r}: "
        data = _with_system_near(_with_factory_near(data, path.parent), path.parent)
        files = apply_layer(files, data, what)
    config = _overridden(files, overrides)
    if sized_overrides is not None:
        config = _overridden(files, [*sized_overrides(config.team().sizes), *overrides])
    config = config.validate()
    if config.baseline.kind == "custom" and not config.baseline.factory.startswith(FROM_PYTHON):
        factory_file(config.baseline.factory)  # it exists (nothing is imported)
    return config


def _overridden(config: Config, overrides: typing.Sequence[str]) -> Config:
    """`config` with each `key.path=value` applied in turn."""
    for item in overrides:
        layer = override_layer(item)
        if "base" in layer:
            raise ConfigError(
                f"--set {item}: base is named in a config file (base: "
                "NAME_OR_PATH) or by --config; --set changes fields"
            )
        config = apply_layer(config, _with_factory_near(layer, pathlib.Path.cwd()))
    return config


def _with_system_near(data: dict, folder: pathlib.Path) -> dict:
    """`system: a/description.yaml` (a relative path, not a shipped name) made absolute,
    relative to `folder` (the config file's, as its `base:`), so that it is found from any
    working directory."""
    system = data.get("system") if isinstance(data, dict) else None
    if not isinstance(system, str) or pathlib.Path(system).suffix not in (".yaml", ".yml"):
        return data
    if pathlib.Path(system).is_absolute():
        return data
    return {**data, "system": str((folder / system).resolve())}


def _with_factory_near(data: dict, folder: pathlib.Path) -> dict:
    """`baseline.factory: file.py:callable` with a relative file made absolute, relative to
    `folder` (the config file's, or the working directory for --set), so that the resolved
    config finds it from anywhere (a sweep's workers, a results directory)."""
    baseline = data.get("baseline") if isinstance(data, dict) else None
    factory = baseline.get("factory") if isinstance(baseline, dict) else None
    if not isinstance(factory, str):
        return data
    file, sep, attribute = factory.rpartition(":")
    if sep and file.endswith(".py") and not pathlib.Path(file).is_absolute():
        data = copy.deepcopy(data)
        data["baseline"]["factory"] = f"{(folder / file).resolve()}:{attribute}"
    return data


def as_config(config) -> Config:
    """A Config as given, or the named config / YAML file a string (or path) names."""
    if isinstance(config, Config):
        return config
    if isinstance(config, (str, pathlib.PurePath)):
        return load_config(str(config))
    raise ConfigError(
        f"config: must be a Config (mm_drake.config.schema.load_config) or the name of "
        f"one, got {type(config).__name__}"
    )


def config_from_yaml(text: str, what: str = "config") -> Config:
    """A config from a whole YAML text (e.g. a results directory's config.yaml), validated."""
    data = read_yaml(text, what)
    if not isinstance(data, dict):
        raise ConfigError(f"{what}: must hold a mapping of fields, got {type(data).__name__}")
    return apply_layer(Config(), data).validate()


def override_layer(item: str) -> dict:
    """`key.path=value` as the nested mapping {key: {path: value}}."""
    key, sep, text = item.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"--set: expected key.path=value, got {item!r}")
    value = read_yaml(text, f"--set {key}: the value {text!r}")
    layer = node = {}
    parts = key.strip().split(".")
    for part in parts[:-1]:
        node[part] = node = {}
    node[parts[-1]] = value
    return layer


def apply_layer(config: Config, data: dict, what: str = "") -> Config:
    """`config` with the fields of `data` loaded onto it by yaml_load_typed (a new Config)."""
    data = _resolve_aliases(copy.deepcopy(data), what)
    _check_shape(Config, data, "", what)
    try:
        return yaml_load_typed(schema=Config, data=yaml.safe_dump(data), defaults=config)
    except Exception as error:  # the shape check above should leave nothing for the loader
        raise ConfigError(f"{what}config: {' '.join(str(error).split())}") from None


def _resolve_aliases(data: dict, what: str) -> dict:
    simulation = data.get("simulation") if isinstance(data, dict) else None
    if not isinstance(simulation, dict):
        return data
    _drop_removed_fields(simulation.get("simulator"), what)
    for alias, field in SIMULATION_ALIASES.items():
        if alias in simulation:
            value = simulation.pop(alias)
            simulator = simulation.setdefault("simulator", {})
            if not isinstance(simulator, dict):
                raise ConfigError(
                    f"{what}simulation.simulator: must be a mapping, got {simulator!r}"
                )
            if field in simulator and simulator[field] != value:
                raise ConfigError(
                    f"{what}simulation.{alias}: {value!r} contradicts "
                    f"simulation.simulator.{field}: {simulator[field]!r}"
                )
            simulator[field] = value
    return data


def _drop_removed_fields(simulator, what: str) -> None:
    """REMOVED_SIMULATOR_FIELDS that this drake lacks, at their one value, taken out of
    `simulation.simulator` (any other value is refused)."""
    if not isinstance(simulator, dict):
        return
    present = field_types(SimulatorConfig)
    for name, value in REMOVED_SIMULATOR_FIELDS.items():
        if name in simulator and name not in present:
            given = simulator.pop(name)
            if type(given) is not type(value) or given != value:
                raise ConfigError(
                    f"{what}simulation.simulator.{name}: this drake ({_drake_version()}) "
                    f"has no such setting and always behaves as {name}: "
                    f"{yaml.safe_dump(value).split()[0]}; allowed: that value, got {given!r}"
                )


def _drake_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f"drake {version('drake')}"
    except PackageNotFoundError:
        return "a drake without package metadata"


def _check_shape(schema, data, path: str, what: str) -> None:
    """Unknown keys and wrong types, named with the full dotted path (checks.check_shape)."""
    check_shape(schema, data, path, _config_shape(what))


def _config_shape(what: str) -> ShapeRules:
    """How checks.check_shape reads a config layer (`what`: the prefix naming its file)."""
    return ShapeRules(
        error=ConfigError,
        what=what,
        root="config",
        fields=field_types,
        allowed=_allowed_keys,
        check=_check_field,
        required={},
    )


def _allowed_keys(schema, path: str, hints) -> list[str]:
    allowed = list(hints)
    if schema is SimulationConfig:
        allowed += list(SIMULATION_ALIASES)
    if schema is Config and not path:
        allowed = ["base", *allowed]
    return allowed


def _check_field(rules: ShapeRules, kind, value, name: str) -> None:
    """One field of a config layer: a section, a list or a mapping of scalars, a scalar."""
    what = rules.what
    if dc.is_dataclass(kind) or kind is SimulatorConfig:
        check_shape(kind, value, name + ".", rules)
    elif typing.get_origin(kind) is list:
        item = typing.get_args(kind)[0]
        if not isinstance(value, list):
            raise ConfigError(f"{what}{name}: must be a list of {item.__name__}, got {value!r}")
        for element in value:
            _check_scalar(item, element, name, value, what)
    elif typing.get_origin(kind) is dict:
        item = typing.get_args(kind)[1]
        if not isinstance(value, dict):
            raise ConfigError(
                f"{what}{name}: must be a mapping of names to {item.__name__}, got {value!r}"
            )
        for key_, element in value.items():
            if not isinstance(key_, str):
                raise ConfigError(f"{what}{name}: names must be strings, got {key_!r}")
            _check_scalar(item, element, f"{name}.{key_}", element, what)
    else:
        _check_scalar(kind, value, name, value, what)


def field_types(schema) -> dict:
    """name -> type of a dataclass or of a Drake struct bound with DefAttributesUsingSerialize
    (SimulatorConfig)."""
    if dc.is_dataclass(schema):
        return typing.get_type_hints(schema)
    return {field.name: field.type for field in schema.__fields__}


def _is_float_text(value) -> bool:
    """YAML 1.1 reads 1e-5 as a string; Drake's loader takes it as the float it is."""
    try:
        float(value)
    except (TypeError, ValueError):
        return False
    return isinstance(value, str)


def _check_scalar(kind, value, name, shown, what) -> None:
    ok = {
        bool: isinstance(value, bool),
        int: isinstance(value, int) and not isinstance(value, bool),
        float: (isinstance(value, (int, float)) and not isinstance(value, bool))
        or _is_float_text(value),
        str: isinstance(value, str),
    }[kind]
    if not ok:
        raise ConfigError(
            f"{what}{name}: must be {'a list of ' if shown is not value else ''}"
            f"{kind.__name__}, got {shown!r}"
        )


# ---------------------------------------------------------------- validation


# The configs validated in this process: (id of the team, snapshot) -> the team (kept alive, so
# that its id stays its own). Config.validate checks a config once.
_VALIDATED: dict = {}
# The desired paths found in reach: (id of the team, q2 start, q2 end, alpha) -> the team.
_PATHS_IN_REACH: dict = {}
CACHE_SIZE = 4096


def _remember(cache: dict, key, team) -> None:
    if len(cache) >= CACHE_SIZE:
        cache.clear()
    cache[key] = team


def _snapshot(value):
    """Every field's value (and its type) as nested tuples: equal for configs that validate
    alike, changed by any change of a field, a list entry or the SimulatorConfig."""
    if isinstance(value, _Section):
        return tuple(_snapshot(getattr(value, field.name)) for field in dc.fields(value))
    if isinstance(value, SimulatorConfig):
        return tuple(_snapshot(getattr(value, field.name)) for field in value.__fields__)
    if isinstance(value, list):
        return ("list", *(_snapshot(entry) for entry in value))
    if isinstance(value, dict):
        return ("dict", *((key, _snapshot(entry)) for key, entry in value.items()))
    return (type(value), value)


def _sized(section, sizes: dict):
    """`section` with each list of zeros (none, the default) of another size than its
    `setting(size=...)` as zeros of that size (a new section; `section` is not changed)."""
    changes = {}
    for field in dc.fields(section):
        value = getattr(section, field.name)
        if isinstance(value, _Section):
            sized = _sized(value, sizes)
            if sized is not value:
                changes[field.name] = sized
            continue
        size = field.metadata.get("size")
        size = sizes[size] if isinstance(size, str) else size
        if (
            isinstance(value, list)
            and size is not None
            and value
            and len(value) != size
            and not any(value)
            and field.default_factory is not dc.MISSING
            and not any(field.default_factory())
        ):
            changes[field.name] = [0.0] * size
    return dc.replace(section, **changes) if changes else section


OBJECT_POSES = ("object_initial", "object_final")  # trajectory.<name>_xyz / _rpy_deg


def _posed(c: "Config", team) -> "Config":
    """`c` with q2_initial_deg / q2_final_deg set from trajectory.object_initial_* /
    object_final_* where given (mm_drake.teams.start_pose.task_q2; a new config)."""
    t = c.trajectory
    given = [name for name in OBJECT_POSES if getattr(t, f"{name}_xyz")]
    for name in OBJECT_POSES:
        for part in ("xyz", "rpy_deg"):
            field, value = f"trajectory.{name}_{part}", getattr(t, f"{name}_{part}")
            if value and len(value) != 3:
                raise ConfigError(
                    f"{field}: must have 3 values or none, got {len(value)} ({value!r})"
                )
            for index, entry in enumerate(value):
                check_number(f"{field}[{index}]", entry)
        if getattr(t, f"{name}_rpy_deg") and name not in given:
            raise ConfigError(
                f"trajectory.{name}_rpy_deg: given without trajectory.{name}_xyz (the object's "
                "position); give both or neither"
            )
    if not given:
        return c
    if team.dimension != 3:
        raise ConfigError(
            f"trajectory.{given[0]}_xyz: the object's pose sets q2 for spatial teams only; "
            f"system {c.system!r} is planar: give trajectory.q2_initial_deg / q2_final_deg"
        )
    import numpy as np

    from ..paper.kinematics import PoseError
    from ..teams.spatial_description import PoseDescription
    from ..teams.start_pose import task_q2

    poses = {
        name: PoseDescription(
            xyz=list(getattr(t, f"{name}_xyz")),
            rpy_deg=list(getattr(t, f"{name}_rpy_deg") or [0.0, 0.0, 0.0]),
        )
        for name in given
    }
    count = team.sizes.independent
    if "object_initial" not in given and len(t.q2_initial_deg) != count:
        raise ConfigError(
            f"trajectory.q2_initial_deg: must have {count} values, got {len(t.q2_initial_deg)} "
            f"({t.q2_initial_deg!r}), or give trajectory.object_initial_xyz"
        )
    try:
        start, end = task_q2(
            team,
            poses.get("object_initial"),
            poses.get("object_final"),
            np.radians(t.q2_initial_deg),
        )
    except PoseError as error:
        which = "object_final" if "the end pose" in str(error) else "object_initial"
        raise ConfigError(f"trajectory.{which}_xyz: {error}") from None
    changes = {"q2_initial_deg": [float(x) for x in np.degrees(start)]}
    if end is not None:
        changes["q2_final_deg"] = [float(x) for x in np.degrees(end)]
    return dc.replace(c, trajectory=dc.replace(t, **changes))


def _check_fields(section, prefix: str, sizes: dict) -> None:
    """Each field against its `setting(...)` declaration; sections recursively."""
    for field in dc.fields(section):
        name, value, meta = f"{prefix}{field.name}", getattr(section, field.name), field.metadata
        if dc.is_dataclass(value):
            _check_fields(value, name + ".", sizes)
            continue
        if isinstance(value, dict):
            for key, entry in value.items():
                check_number(f"{name}.{key}", entry)
            continue
        if meta.get("choices") and value not in meta["choices"]:
            raise ConfigError(f"{name}: must be one of {', '.join(meta['choices'])}, got {value!r}")
        bounds = {k: meta.get(k) for k in ("low", "high", "low_open", "high_open")}
        if isinstance(value, list):
            size = meta.get("size")
            size = sizes[size] if isinstance(size, str) else size
            if size is not None and len(value) != size:
                raise ConfigError(f"{name}: must have {size} values, got {len(value)} ({value!r})")
            if bounds["low"] is not None or bounds["high"] is not None:
                for index, entry in enumerate(value):
                    check_number(f"{name}[{index}]", entry, **bounds)
        elif (
            isinstance(value, (int, float))
            and not isinstance(value, bool)
            and (bounds["low"] is not None or bounds["high"] is not None)
        ):
            check_number(name, value, **bounds)


def _check_consistency(c: Config, team) -> None:
    """The checks that involve more than one field."""
    for section in ("plant_parameters", "controller_parameters"):
        p = getattr(c, section)
        try:
            ModelParameters.from_lists(p.three_link, p.two_link)
        except (TypeError, ValueError) as error:
            raise ConfigError(f"{section}.{error}") from None
        if team.name != "paper" and p != getattr(Config(), section):
            raise ConfigError(
                f"{section}: sets the paper's Table I values, which system "
                f"{c.system!r} does not use (its description holds its true and "
                "nominal values; controller_model: exact gives the controller "
                "the true ones)"
            )
    _check_path_reachable(c.trajectory, team)
    if c.tasks.kind == "family":
        from .tasks import check_tasks

        check_tasks(c, team)
    elif dc.replace(c.tasks, seed=0) != TasksConfig():  # the seed may be set (--seed sets it)
        raise ConfigError(
            "tasks.kind: 'fixed' runs the trajectory section's task in every trial; the other "
            "tasks fields need tasks.kind: family"
        )
    _check_simulator(c)
    _check_sensor_stability(c)
    from .loop import check_loop

    check_loop(c, team)
    n = c.network
    if n.enabled and c.estimator.kind == "exact" and n.acceleration_input == "estimated":
        raise ConfigError(
            "estimator.kind: 'exact' feeds the true acceleration to the network, an "
            "algebraic loop through v; allowed with network.enabled: false or "
            "network.acceleration_input: desired"
        )
    layers = len(n.hidden_sizes) + 1
    if n.layer_rates and len(n.layer_rates) != layers:
        raise ConfigError(
            f"network.layer_rates: must be empty or have {layers} values (one per "
            f"layer of network.hidden_sizes {n.hidden_sizes} and the output "
            f"layer), got {len(n.layer_rates)} ({n.layer_rates!r})"
        )
    b = c.baseline
    if b.kind != "none" and n.enabled:
        raise ConfigError(
            f"baseline.kind: {b.kind!r} replaces the network; set network.enabled: false"
        )
    if b.kind != "none" and c.estimator.kind == "exact":
        raise ConfigError(
            "estimator.kind: 'exact' with a compensator closes an algebraic loop; use kalman"
        )
    if b.kind == "custom":
        check_factory(b.factory)
    else:
        if b.factory:
            raise ConfigError(
                f"baseline.factory: only used with baseline.kind: custom (kind is "
                f"{b.kind!r}), got {b.factory!r}"
            )
        if b.parameters:
            raise ConfigError(
                f"baseline.parameters: only used with baseline.kind: custom (kind "
                f"is {b.kind!r}), got {b.parameters!r}"
            )
    sc = c.scenario
    if sc.noise_lambda > 0 and c.force_sensor.time_constant == 0 and not c.loop.sampled:
        raise ConfigError(
            "scenario.noise_lambda: force noise enters through the force sensor; "
            "set force_sensor.time_constant > 0 (e.g. 0.03)"
        )
    start = [a + b for a, b in zip(c.trajectory.q2_initial_deg, sc.initial_offset_deg)]
    _check_pose("scenario.initial_offset_deg", start, team)
    s = c.simulation
    if s.publish_period > s.trial_duration:
        raise ConfigError(
            f"simulation.publish_period: must be in (0, {s.trial_duration:g}] "
            f"(simulation.trial_duration), got {s.publish_period!r}"
        )


def _check_simulator(c: Config) -> None:
    s = c.simulation.simulator
    name = "simulation.simulator"
    schemes = GetIntegrationSchemes()
    if s.integration_scheme not in schemes:
        raise ConfigError(
            f"simulation.integration_scheme ({name}.integration_scheme): must be "
            f"one of {', '.join(schemes)}, got {s.integration_scheme!r}"
        )
    check_number(
        "simulation.step (simulation.simulator.max_step_size)",
        s.max_step_size,
        0,
        0.05,
        low_open=True,
    )
    check_number(f"{name}.accuracy", s.accuracy, 0, 1, low_open=True)
    check_number(f"{name}.target_realtime_rate", s.target_realtime_rate, 0)
    if s.start_time != 0:
        raise ConfigError(f"{name}.start_time: every trial starts at 0, got {s.start_time!r}")


def _check_sensor_stability(c: Config) -> None:
    tf, scheme = c.force_sensor.time_constant, c.simulation.integration_scheme
    limit = REAL_STABILITY_LIMIT.get(scheme)
    if tf > 0 and limit is not None:
        smallest = c.simulation.step * (1 + max(c.gains.kf)) / limit
        if tf <= smallest:
            raise ConfigError(
                f"force_sensor.time_constant: must be > {smallest:.4g} s for {scheme} at a "
                f"{c.simulation.step:g} s step (the sensor's pole -(1 + Kf)/tf must lie in the "
                f"integrator's stability region), got {tf!r}"
            )


def _check_pose(name: str, q2_deg, team) -> None:
    import numpy as np

    from ..paper.kinematics import PoseError

    try:
        team.check_pose(np.radians(q2_deg))
    except PoseError as error:
        raise ConfigError(f"{name}: the starting pose {list(q2_deg)} deg: {error}") from None


def _check_path_reachable(t: TrajectoryConfig, team) -> None:
    """Every pose on the desired path must be in reach and away from singular poses."""
    import numpy as np

    from ..core.trajectory import third_order_exponential
    from ..paper.kinematics import PoseError

    key = (id(team), tuple(t.q2_initial_deg), tuple(t.q2_final_deg), t.alpha)
    if _PATHS_IN_REACH.get(key) is team:
        return
    start, end = np.radians(t.q2_initial_deg), np.radians(t.q2_final_deg)
    path = [
        third_order_exponential(time, start, end, t.alpha)[0]
        for time in np.linspace(0.0, 10.0 / t.alpha, 201)
    ]
    try:
        team.check_path(path)
    except PoseError as error:
        which = "q2_initial_deg" if getattr(error, "index", None) == 0 else "q2_final_deg"
        raise ConfigError(
            f"trajectory.{which}: the path from {t.q2_initial_deg} to "
            f"{t.q2_final_deg} deg leaves the closed chain's workspace: "
            f"{error}"
        ) from None
    _remember(_PATHS_IN_REACH, key, team)
