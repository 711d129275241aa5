"""The experiment's configuration: dataclasses loaded from YAML with Drake's yaml_load_typed,
named configs shipped in mm_drake/configs/, `key.path=value` overrides, and validation that names
the field, the value and what is allowed.

yaml_load_typed assigns fields after constructing the defaults (a __post_init__ only sees the
defaults), so every config is validated explicitly after loading (`Config.validate`).
"""

import dataclasses as dc
import math
import pathlib
import re
import typing

import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from .parameters import TABLE_I_ESTIMATED, TABLE_I_TRUE, ModelParameters

CONFIG_DIR = pathlib.Path(__file__).parent / "configs"
INTEGRATION_SCHEMES = ("runge_kutta2", "runge_kutta3", "runge_kutta5", "radau3",
                       "implicit_euler", "semi_explicit_euler", "explicit_euler")


# Where each explicit scheme is stable on the negative real axis (|h p| for a pole p): the
# force-sensor pole -(1 + Kf)/tf must lie inside at the fixed step.
REAL_STABILITY_LIMIT = {"runge_kutta2": 2.0, "runge_kutta3": 2.51, "runge_kutta5": 3.3,
                        "explicit_euler": 2.0, "semi_explicit_euler": 2.0}


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader with YAML 1.2 floats: 1e-5 is a number, not a string."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def parse_yaml(text: str):
    return yaml.load(text, Loader=_Loader)


class ConfigError(ValueError):
    """A config that cannot be used; the message names the field, the value and what is allowed."""


@dc.dataclass
class ParameterConfig:
    """c1..c6 of the 3-link arm and c4..c6 of the 2-link arm (Table I), kg m^2."""
    three_link: list[float] = dc.field(default_factory=lambda: TABLE_I_TRUE.as_lists()[0])
    two_link: list[float] = dc.field(default_factory=lambda: TABLE_I_TRUE.as_lists()[1])

    def build(self) -> ModelParameters:
        return ModelParameters.from_lists(self.three_link, self.two_link)


def _estimated() -> ParameterConfig:
    three, two = TABLE_I_ESTIMATED.as_lists()
    return ParameterConfig(three_link=three, two_link=two)


@dc.dataclass
class GainConfig:
    """Eq. (6): Kp (1/s^2) and Kv (1/s) on q21, q22; Kf on lambda1..3."""
    kp: list[float] = dc.field(default_factory=lambda: [50.0, 50.0])
    kv: list[float] = dc.field(default_factory=lambda: [10.0, 20.0])
    kf: list[float] = dc.field(default_factory=lambda: [10.0, 10.0, 10.0])


@dc.dataclass
class TrajectoryConfig:
    """The third-order exponentials of section 6."""
    alpha: float = 5.0
    q2_initial_deg: list[float] = dc.field(default_factory=lambda: [90.0, 30.0])
    q2_final_deg: list[float] = dc.field(default_factory=lambda: [70.0, 60.0])
    lambda_initial: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    lambda_final: list[float] = dc.field(default_factory=lambda: [5.0, 0.0, 0.0])


@dc.dataclass
class EstimatorConfig:
    """kind: "kalman" (the paper: Kalman-filtered velocities) or "exact" (the plant's true
    acceleration; only without a compensator, since with one it closes an algebraic loop)."""
    kind: str = "kalman"
    bandwidth: float = 100.0  # rad/s, see mm_drake.estimator


@dc.dataclass
class ForceSensorConfig:
    """time_constant 0: the force loop is closed exactly inside the plant (the paper). > 0: a
    first-order force sensor with that time constant (s) and the law applied explicitly."""
    time_constant: float = 0.0


@dc.dataclass
class NetworkConfig:
    """The compensator network (section 4), 6 inputs -> hidden_sizes -> 5 outputs, g = c tanh."""
    enabled: bool = True
    hidden_sizes: list[int] = dc.field(default_factory=lambda: [20, 20])
    hidden_scale: float = 1.0
    output_scale: list[float] = dc.field(default_factory=lambda: [30.0, 25.0, 5.0, 30.0, 25.0])
    biases: bool = False
    learning_rate: float = 5e-5
    # "uniform": each layer U(-s, s); "glorot": s times the Glorot-uniform bound of the layer.
    init: str = "uniform"
    init_scale: list[float] = dc.field(default_factory=lambda: [1e-5, 1e-5, 1e-5])
    # Centre and scale each input by its mid-point and half-range over the desired task.
    normalize_inputs: bool = False
    # The acceleration the network reads: "estimated" (the paper) or "desired".
    acceleration_input: str = "estimated"
    # "continuous": eq. (16), the weights learn during the trial (the paper). "per_trial": the
    # rate of eq. (16) accumulates during the trial and is applied at its end (the setting of
    # Theorem 2's proof).
    update: str = "continuous"
    seed: int = 0


@dc.dataclass
class BaselineConfig:
    """Another compensator in the network's place (issue: baselines). kind "none": the network
    section decides; "ilc": iterative learning control (mm_drake.ilc); "adaptive": Lewis's
    adaptive network with e-modification (mm_drake.adaptive). Needs network.enabled: false."""
    kind: str = "none"
    ilc_gain: float = 0.5
    ilc_window: int = 5
    adaptive_hidden: int = 20
    adaptive_F: float = 0.5
    adaptive_G: float = 0.5
    adaptive_kappa: float = 0.01
    adaptive_seed: int = 0


@dc.dataclass
class ScenarioConfig:
    """Robustness scenarios (mm_drake.scenarios): all zero is the paper's ideal plant."""
    noise_q: float = 0.0           # rad, std of the measurement noise on each joint angle
    noise_qdot: float = 0.0        # rad/s
    noise_lambda: float = 0.0      # N (N m for lambda3); needs force_sensor.time_constant > 0
    noise_seed: int = 0
    friction_viscous: list[float] = dc.field(default_factory=lambda: [0.0] * 5)  # N m s/rad
    friction_coulomb: list[float] = dc.field(default_factory=lambda: [0.0] * 5)  # N m
    friction_growth: float = 0.0   # per trial: coefficients x (1 + growth (p - 1))
    payload_mass: float = 0.0      # kg at the common tip, from trial payload_trial on
    payload_trial: int = 0         # 0: no payload
    initial_offset_deg: list[float] = dc.field(default_factory=lambda: [0.0, 0.0])


@dc.dataclass
class SimulationConfig:
    trial_duration: float = 2.0        # s
    # RK3 at the paper's 5 ms step: mu of `working` within 0.3 % of a 0.5 ms reference over 20
    # trials (tests/test_accuracy.py). RK2 is 1.6x cheaper but 2.4 % off with `working`'s
    # learning rate (the learning amplifies the integration error); explicit Euler breaks the
    # residual bound.
    integration_scheme: str = "runge_kutta3"
    step: float = 0.005                # s, fixed (the paper's step)
    publish_period: float = 0.005      # s, for logs and metrics
    baumgarte: float = 20.0            # 1/s, the plant's drift stabilisation
    residual_bound: float = 1e-5       # the monitor stops a trial above this constraint residual
    signal_bound: float = 1e6          # ... and when any signal's magnitude exceeds this


@dc.dataclass
class Config:
    plant_parameters: ParameterConfig = dc.field(default_factory=ParameterConfig)
    controller_parameters: ParameterConfig = dc.field(default_factory=_estimated)
    gains: GainConfig = dc.field(default_factory=GainConfig)
    trajectory: TrajectoryConfig = dc.field(default_factory=TrajectoryConfig)
    estimator: EstimatorConfig = dc.field(default_factory=EstimatorConfig)
    force_sensor: ForceSensorConfig = dc.field(default_factory=ForceSensorConfig)
    network: NetworkConfig = dc.field(default_factory=NetworkConfig)
    baseline: BaselineConfig = dc.field(default_factory=BaselineConfig)
    scenario: ScenarioConfig = dc.field(default_factory=ScenarioConfig)
    simulation: SimulationConfig = dc.field(default_factory=SimulationConfig)
    trials: int = 250
    # Trials whose full logs are kept (the paper's figures use 1, 5, 6, 10, 11 and the last).
    keep_logs: list[int] = dc.field(default_factory=lambda: [1, 5, 6, 10, 11])

    def validate(self) -> "Config":
        _validate(self)
        return self

    def to_yaml(self) -> str:
        return yaml_dump_typed(self)


# ---------------------------------------------------------------- loading

def named_configs() -> list[str]:
    return sorted(p.stem for p in CONFIG_DIR.glob("*.yaml"))


def load_config(name_or_path: str = "paper", overrides: typing.Sequence[str] = ()) -> Config:
    """A named config (see `named_configs()`) or a YAML file, then `key.path=value` overrides,
    loaded with yaml_load_typed and validated. Raises ConfigError."""
    path = pathlib.Path(name_or_path)
    if not (path.suffix in (".yaml", ".yml") or path.is_file()):
        path = CONFIG_DIR / f"{name_or_path}.yaml"
        if not path.exists():
            raise ConfigError(f"config: unknown name {name_or_path!r}; named configs are "
                              f"{', '.join(named_configs())}, or give a path to a YAML file")
    try:
        text = path.read_text()
    except OSError as error:
        raise ConfigError(f"config: cannot read {str(path)!r}: {error.strerror}") from None
    try:
        data = parse_yaml(text) or {}
    except yaml.YAMLError as error:
        raise ConfigError(f"config: {str(path)!r} is not valid YAML: "
                          f"{' '.join(str(error).split())}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"config: {str(path)!r} must hold a mapping of fields, got "
                          f"{type(data).__name__}")
    for item in overrides:
        _apply_override(data, item)
    return config_from_data(data)


def config_from_data(data: dict) -> Config:
    _check_shape(Config, data, "")
    try:
        config = yaml_load_typed(schema=Config, data=yaml.safe_dump(data))
    except Exception as error:  # the shape check above should leave nothing for the loader
        raise ConfigError(f"config: {error}") from None
    return config.validate()


def _apply_override(data: dict, item: str) -> None:
    key, sep, text = item.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"--set: expected key.path=value, got {item!r}")
    try:
        value = parse_yaml(text)
    except yaml.YAMLError:
        raise ConfigError(f"--set {key}: cannot parse value {text!r}") from None
    parts = key.strip().split(".")
    node = data
    for part in parts[:-1]:
        node = node.setdefault(part, {})
        if not isinstance(node, dict):
            raise ConfigError(f"--set {key}: {part!r} is not a section")
    node[parts[-1]] = value


def _check_shape(schema, data, path: str) -> None:
    """Unknown keys and wrong types, named with the full dotted path."""
    if not isinstance(data, dict):
        raise ConfigError(f"{path or 'config'}: must be a mapping, got {data!r}")
    hints = typing.get_type_hints(schema)
    for key, value in data.items():
        name = f"{path}{key}"
        if key not in hints:
            raise ConfigError(f"{name}: unknown field; allowed: {', '.join(hints)}")
        kind = hints[key]
        if dc.is_dataclass(kind):
            _check_shape(kind, value, name + ".")
        elif typing.get_origin(kind) is list:
            item = typing.get_args(kind)[0]
            if not isinstance(value, list):
                raise ConfigError(f"{name}: must be a list of {item.__name__}, got {value!r}")
            for element in value:
                _check_scalar(item, element, name, value)
        else:
            _check_scalar(kind, value, name, value)


def _check_scalar(kind, value, name, shown) -> None:
    ok = {bool: isinstance(value, bool),
          int: isinstance(value, int) and not isinstance(value, bool),
          float: isinstance(value, (int, float)) and not isinstance(value, bool),
          str: isinstance(value, str)}[kind]
    if not ok:
        raise ConfigError(f"{name}: must be {'a list of ' if shown is not value else ''}"
                          f"{kind.__name__}, got {shown!r}")


# ---------------------------------------------------------------- validation

def _number(name, value, low=None, high=None, low_open=False, high_open=False):
    text = _range_text(low, high, low_open, high_open)
    if not (isinstance(value, (int, float)) and math.isfinite(value)):
        raise ConfigError(f"{name}: must be a finite number {text}, got {value!r}")
    if low is not None and (value < low or (low_open and value == low)):
        raise ConfigError(f"{name}: must be {text}, got {value!r}")
    if high is not None and (value > high or (high_open and value == high)):
        raise ConfigError(f"{name}: must be {text}, got {value!r}")


def _range_text(low, high, low_open, high_open):
    if low is not None and high is not None:
        return f"in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
    if low is not None:
        return f"{'>' if low_open else '>='} {low:g}"
    if high is not None:
        return f"{'<' if high_open else '<='} {high:g}"
    return ""


def _vector(name, values, size, low=None, high=None, low_open=False):
    if len(values) != size:
        raise ConfigError(f"{name}: must have {size} values, got {len(values)} ({values!r})")
    for index, value in enumerate(values):
        _number(f"{name}[{index}]", value, low, high, low_open)


def _choice(name, value, allowed):
    if value not in allowed:
        raise ConfigError(f"{name}: must be one of {', '.join(allowed)}, got {value!r}")


def _validate(c: Config) -> None:
    for section in ("plant_parameters", "controller_parameters"):
        p = getattr(c, section)
        _vector(f"{section}.three_link", p.three_link, 6)
        _vector(f"{section}.two_link", p.two_link, 3)
    _vector("gains.kp", c.gains.kp, 2, 0, low_open=True)
    _vector("gains.kv", c.gains.kv, 2, 0, low_open=True)
    _vector("gains.kf", c.gains.kf, 3, 0)
    t = c.trajectory
    _number("trajectory.alpha", t.alpha, 0, 1e3, low_open=True)
    _vector("trajectory.q2_initial_deg", t.q2_initial_deg, 2, -360, 360)
    _vector("trajectory.q2_final_deg", t.q2_final_deg, 2, -360, 360)
    _vector("trajectory.lambda_initial", t.lambda_initial, 3, -1e4, 1e4)
    _vector("trajectory.lambda_final", t.lambda_final, 3, -1e4, 1e4)
    _check_path_reachable(t)
    _choice("estimator.kind", c.estimator.kind, ("kalman", "exact"))
    _number("estimator.bandwidth", c.estimator.bandwidth, 0, 1e4, low_open=True)
    _number("force_sensor.time_constant", c.force_sensor.time_constant, 0, 10)
    _check_sensor_stability(c)
    n = c.network
    if not 1 <= len(n.hidden_sizes) <= 4:
        raise ConfigError(f"network.hidden_sizes: must list 1 to 4 layer sizes, got "
                          f"{n.hidden_sizes!r}")
    for index, size in enumerate(n.hidden_sizes):
        if not 1 <= size <= 1024:
            raise ConfigError(f"network.hidden_sizes[{index}]: must be in [1, 1024], got {size!r}")
    _number("network.hidden_scale", n.hidden_scale, 0, 1e3, low_open=True)
    _vector("network.output_scale", n.output_scale, 5, 0, 1e4, low_open=True)
    _number("network.learning_rate", n.learning_rate, 0, 1.0)
    _choice("network.init", n.init, ("uniform", "glorot"))
    _vector("network.init_scale", n.init_scale, len(n.hidden_sizes) + 1, 0, 1e3)
    _choice("network.acceleration_input", n.acceleration_input, ("estimated", "desired"))
    _choice("network.update", n.update, ("continuous", "per_trial"))
    if not 0 <= n.seed < 2 ** 32:
        raise ConfigError(f"network.seed: must be in [0, 2^32), got {n.seed!r}")
    if n.enabled and c.estimator.kind == "exact" and n.acceleration_input == "estimated":
        raise ConfigError("estimator.kind: 'exact' feeds the true acceleration to the network, an "
                          "algebraic loop through v; allowed with network.enabled: false or "
                          "network.acceleration_input: desired")
    b = c.baseline
    _choice("baseline.kind", b.kind, ("none", "ilc", "adaptive"))
    if b.kind != "none" and n.enabled:
        raise ConfigError(f"baseline.kind: {b.kind!r} replaces the network; set "
                          "network.enabled: false")
    _number("baseline.ilc_gain", b.ilc_gain, 0, 2, high_open=True)
    if not 1 <= b.ilc_window <= 401:
        raise ConfigError(f"baseline.ilc_window: must be in [1, 401] samples, got {b.ilc_window!r}")
    if not 1 <= b.adaptive_hidden <= 1024:
        raise ConfigError(f"baseline.adaptive_hidden: must be in [1, 1024], got "
                          f"{b.adaptive_hidden!r}")
    _number("baseline.adaptive_F", b.adaptive_F, 0, 1e3)
    _number("baseline.adaptive_G", b.adaptive_G, 0, 1e3)
    _number("baseline.adaptive_kappa", b.adaptive_kappa, 0, 1e3)
    if b.kind != "none" and c.estimator.kind == "exact":
        raise ConfigError("estimator.kind: 'exact' with a compensator closes an algebraic loop; "
                          "use kalman")
    sc = c.scenario
    _number("scenario.noise_q", sc.noise_q, 0, 1)
    _number("scenario.noise_qdot", sc.noise_qdot, 0, 10)
    _number("scenario.noise_lambda", sc.noise_lambda, 0, 100)
    if sc.noise_lambda > 0 and c.force_sensor.time_constant == 0:
        raise ConfigError("scenario.noise_lambda: force noise enters through the force sensor; "
                          "set force_sensor.time_constant > 0 (e.g. 0.03)")
    if not 0 <= sc.noise_seed < 2 ** 31:
        raise ConfigError(f"scenario.noise_seed: must be in [0, 2^31), got {sc.noise_seed!r}")
    _vector("scenario.friction_viscous", sc.friction_viscous, 5, 0, 100)
    _vector("scenario.friction_coulomb", sc.friction_coulomb, 5, 0, 100)
    _number("scenario.friction_growth", sc.friction_growth, 0, 10)
    _number("scenario.payload_mass", sc.payload_mass, 0, 100)
    if sc.payload_trial < 0:
        raise ConfigError(f"scenario.payload_trial: must be >= 0 (0: none), got "
                          f"{sc.payload_trial!r}")
    _vector("scenario.initial_offset_deg", sc.initial_offset_deg, 2, -20, 20)
    start = [a + b for a, b in zip(c.trajectory.q2_initial_deg, sc.initial_offset_deg)]
    _check_pose("scenario.initial_offset_deg", start)
    s = c.simulation
    _number("simulation.trial_duration", s.trial_duration, 0, 1e3, low_open=True)
    _choice("simulation.integration_scheme", s.integration_scheme, INTEGRATION_SCHEMES)
    _number("simulation.step", s.step, 0, 0.05, low_open=True)
    _number("simulation.publish_period", s.publish_period, 0, s.trial_duration, low_open=True)
    _number("simulation.baumgarte", s.baumgarte, 0, 1e3)
    _number("simulation.residual_bound", s.residual_bound, 0, 1, low_open=True)
    _number("simulation.signal_bound", s.signal_bound, 0, low_open=True)
    if not 1 <= c.trials <= 100000:
        raise ConfigError(f"trials: must be in [1, 100000], got {c.trials!r}")
    for index, trial in enumerate(c.keep_logs):
        if trial < 1:
            raise ConfigError(f"keep_logs[{index}]: must be a trial number >= 1, got {trial!r}")


def _check_sensor_stability(c: Config) -> None:
    tf, scheme = c.force_sensor.time_constant, c.simulation.integration_scheme
    limit = REAL_STABILITY_LIMIT.get(scheme)
    if tf > 0 and limit is not None:
        smallest = c.simulation.step * (1 + max(c.gains.kf)) / limit
        if tf <= smallest:
            raise ConfigError(
                f"force_sensor.time_constant: must be > {smallest:.4g} s for {scheme} at a "
                f"{c.simulation.step:g} s step (the sensor's pole -(1 + Kf)/tf must lie in the "
                f"integrator's stability region), got {tf!r}")


def _check_pose(name: str, q2_deg) -> None:
    import numpy as np
    from .kinematics import PoseError, omega
    try:
        omega(np.radians(q2_deg), singular_margin=1e-3)
    except PoseError as error:
        raise ConfigError(f"{name}: the starting pose {list(q2_deg)} deg: {error}") from None


def _check_path_reachable(t: TrajectoryConfig) -> None:
    """Every pose on the desired path must be in reach and away from singular poses."""
    import numpy as np
    from .kinematics import PoseError, omega
    from .reference import third_order_exponential
    start, end = np.radians(t.q2_initial_deg), np.radians(t.q2_final_deg)
    for time in np.linspace(0.0, 10.0 / t.alpha, 201):
        q2 = third_order_exponential(time, start, end, t.alpha)[0]
        try:
            omega(q2, singular_margin=1e-3)
        except PoseError as error:
            which = "q2_initial_deg" if time == 0 else "q2_final_deg"
            raise ConfigError(f"trajectory.{which}: the path from {t.q2_initial_deg} to "
                              f"{t.q2_final_deg} deg leaves robot 1's workspace: {error}") from None
