"""The config's sections: each a dataclass whose fields are declared with `setting(...)` (its
default, unit, range, size and text), loaded by Drake's `yaml_load_typed` and frozen by
`Config.validate` (mm_drake.config.schema, which assembles them into `Config`)."""

# No `from __future__ import annotations`: Drake's yaml_load_typed reads the field types.
import copy
import dataclasses as dc

from pydrake.common.yaml import yaml_dump_typed
from pydrake.systems.analysis import SimulatorConfig

from ..paper.table_i import TABLE_I_ESTIMATED, TABLE_I_TRUE, ModelParameters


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


class Section:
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
            if isinstance(value, Section):
                value._freeze()
        object.__setattr__(self, "_frozen", True)


@dc.dataclass
class ParameterConfig(Section):
    """c1..c6 of the 3-link arm and c4..c6 of the 2-link arm (Table I)."""

    three_link: list[float] = setting(
        TABLE_I_TRUE.as_lists()[0], unit="kg m^2", size=6, doc="c1..c6 of robot 1 (Appendix G)"
    )
    two_link: list[float] = setting(
        TABLE_I_TRUE.as_lists()[1], unit="kg m^2", size=3, doc="c4..c6 of robot 2 (Appendix G)"
    )

    def build(self) -> ModelParameters:
        return ModelParameters.from_lists(self.three_link, self.two_link)


def estimated() -> ParameterConfig:
    three, two = TABLE_I_ESTIMATED.as_lists()
    return ParameterConfig(three_link=three, two_link=two)


@dc.dataclass
class GainConfig(Section):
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
class TrajectoryConfig(Section):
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
class TasksConfig(Section):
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
class LoopConfig(Section):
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
class EstimatorConfig(Section):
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
class ForceSensorConfig(Section):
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
class NetworkConfig(Section):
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
class BaselineConfig(Section):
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
class ScenarioConfig(Section):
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


def default_simulator() -> SimulatorConfig:
    # RK3 at the paper's 5 ms step (tests/test_accuracy.py: within 1 % of a 0.5 ms step)
    return SimulatorConfig(
        integration_scheme="runge_kutta3",
        max_step_size=0.005,
        use_error_control=False,
    )


@dc.dataclass(eq=False)
class SimulationConfig(Section):
    """How each trial is simulated and when it is stopped."""

    trial_duration: float = setting(
        2.0, unit="s", low=0, high=1e3, low_open=True, doc="length of a trial"
    )
    simulator: SimulatorConfig = dc.field(
        default_factory=default_simulator,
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
