"""The closed loop of Figure 1 as one Drake Diagram, built from a config resolved for its team
(mm_drake.config.resolve: the task's poses, every trial's task, the real loop, the start pose,
once), and the Simulator that runs it. The diagram's default context is the task's start (trial
1's): the plant at rest at `initial_pose(config)`, so
`Simulator(build_diagram(config)).AdvanceTo(t)` runs the first trial (docs/PYTHON_API.md).
build_diagram, make_reference, make_compensator, desired_motion, desired_force and
initial_pose take a Config (or its name) or a Resolved and resolve it (once per config in a
process); the functions build_diagram hands the Resolved to take only that."""

from __future__ import annotations

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    DiscreteTimeDelay,
    Integrator,
    LinearSystem,
    LogVectorOutput,
    MatrixGain,
    RandomSource,
    Saturation,
    ZeroOrderHold,
)

from ..chain import network
from ..chain.closed_chain import Gains
from ..chain.learning_law import LearningLaw, layer_weight_scale
from ..config.loop import LoopPlan, explicit_force_law
from ..config.resolve import Resolved, resolve
from ..config.schema import Config, ConfigError, as_config
from ..config.tasks import segment_starts, task_force, task_motion
from ..core.layout import reference_layout
from ..systems.adaptive import AdaptiveCompensator
from ..systems.compensator import NeuralCompensator
from ..systems.cooperative import CooperativeController, CooperativePlant
from ..systems.estimator import make_acceleration_estimator
from ..systems.faults import JointFriction, friction_scale
from ..systems.ilc import IterativeLearningCompensator
from ..systems.loop import EffortMonitor, LimitClock, Quantizer
from ..systems.reference import ReferenceParameters
from ..systems.reference import make_reference as make_reference_system

# The loggers every diagram has: name -> (subsystem, output port).
LOGS = {
    "state_log": ("plant", "state"),
    "lambda_log": ("plant", "lambda"),
    "residual_log": ("plant", "constraint_residual"),
    "delta_v_log": ("controller", "delta_v"),
    "reference_log": ("reference", "reference"),
    "tau_log": ("controller", "tau"),  # the controller's torques (mm-drake bench's peak torque)
}

# The real loop's blocks that hold a sample (docs/LOOP.md), in the order a trial's start
# fills them: the sensors (a hold, or a delay that also samples), the reference, the
# compensator's output (a compensator that does not sample itself), the actuation delay.
SAMPLERS = (
    "hold_state",
    "delay_state",
    "hold_acceleration",
    "delay_acceleration",
    "hold_lambda",
    "delay_lambda",
    "hold_reference",
    "hold_v",
    "actuation_delay",
)


def with_given_compensator(config: Config | Resolved, compensator) -> Config | Resolved:
    """The config of a run with `compensator` (given from Python) in the compensator's place
    (mm_drake.systems.custom.with_compensator); `config` itself without one."""
    if compensator is None:
        return config
    from ..systems.custom import with_compensator

    given = config.config if isinstance(config, Resolved) else as_config(config)
    return with_compensator(given, compensator)


def _only_resolved(value, name: str) -> Resolved:
    """`value` when it is a Resolved (what build_diagram passes on), else TypeError."""
    if not isinstance(value, Resolved):
        raise TypeError(
            f"{name}: takes a resolved config (mm_drake.config.resolve.resolve(config)), got "
            f"{type(value).__name__}"
        )
    return value


def reference_parameters(resolved: Resolved, task=None) -> ReferenceParameters:
    """The reference's task (systems.reference.ReferenceParameters) of `task` (a
    config.tasks.TrialTask; default: trial 1's of the config's plan)."""
    config = _only_resolved(resolved, "reference_parameters").config
    task = resolved.tasks.task(1) if task is None else task
    t = config.trajectory
    return ReferenceParameters.of_task(
        np.radians(t.q2_initial_deg),
        [*(np.radians(via) for via in task.via_deg), np.radians(task.goal_deg)],
        segment_starts(config),
        t.lambda_initial,
        task.lambda_final,
        task.alpha,
    )


def make_reference(config: Config | Resolved):
    """The reference system of the config's tasks, at trial 1's (mm_drake.systems.reference)."""
    return make_reference_system(reference_parameters(resolve(config)))


def desired_motion(config: Config | Resolved, time: float, task=None):
    """(q2^d, q2dot^d, q2ddot^d) at `time`, arrays, of `task` (default: trial 1's)."""
    resolved = resolve(config)
    task = resolved.tasks.task(1) if task is None else task
    return task_motion(resolved.config, task, time)


def desired_force(config: Config | Resolved, time: float, task=None) -> np.ndarray:
    """lambda^d at `time` of `task` (default: trial 1's)."""
    resolved = resolve(config)
    task = resolved.tasks.task(1) if task is None else task
    return task_force(resolved.config, task, time)


def input_normalization(resolved: Resolved):
    """(centre, half range) of each network input over the desired task (over every training
    task of a task family, never the held-out ones): q2, q2dot, q2ddot."""
    config, plan = _only_resolved(resolved, "input_normalization").config, resolved.tasks
    times = np.linspace(0.0, config.simulation.trial_duration, 401)
    tasks = {task for task, phase in zip(plan.tasks, plan.phases) if phase != "held_out"}
    samples = np.array(
        [
            np.concatenate(task_motion(config, task, t))
            for task in sorted(tasks, key=plan.tasks.index)
            for t in times
        ]
    )
    low, high = samples.min(axis=0), samples.max(axis=0)
    half = 0.5 * (high - low)
    return 0.5 * (high + low), np.where(half > 1e-12, half, 1.0)


def network_spec(config: Config):
    """The NetworkSpec of config.network (enabled or not): 3 k inputs, n outputs."""
    n = config.network
    return network.make_spec(
        n.hidden_sizes,
        n.hidden_scale,
        n.output_scale,
        n.biases,
        inputs=config.team().sizes.network_inputs,
    )


def make_network(config: Config):
    """(spec, initial Theta) of the compensator network: 3 k inputs, n outputs."""
    n, spec = config.network, network_spec(config)
    return spec, network.initial_weights(spec, n.init, n.init_scale, n.seed)


def _add_noise(builder, signal, std, name: str, period: float):
    """signal + white Gaussian noise of the given std per entry (held for one period), as
    subsystems NAME_noise (RandomSource, Gain) and measured_NAME (Adder); or signal itself."""
    std = np.asarray(std, dtype=float)
    if not std.any():
        return signal
    n = len(std)
    source = builder.AddNamedSystem(
        f"{name}_noise", RandomSource(RandomDistribution.kGaussian, n, period)
    )
    scale = builder.AddNamedSystem(f"{name}_noise_std", MatrixGain(np.diag(std)))
    total = builder.AddNamedSystem(f"measured_{name}", Adder(2, n))
    builder.Connect(source.get_output_port(), scale.get_input_port())
    builder.Connect(signal, total.get_input_port(0))
    builder.Connect(scale.get_output_port(), total.get_input_port(1))
    return total.get_output_port()


def _sample(builder, signal, size: int, name: str, loop: LoopPlan):
    """`signal` sampled every loop.period: a ZeroOrderHold ``hold_NAME``, or with a measurement
    delay of d periods a DiscreteTimeDelay ``delay_NAME`` (it samples too: its output is the
    sample of d periods before)."""
    if loop.measurement_steps:
        block = DiscreteTimeDelay(loop.period, loop.measurement_steps, size)
        system = builder.AddNamedSystem(f"delay_{name}", block)
    else:
        system = builder.AddNamedSystem(f"hold_{name}", ZeroOrderHold(loop.period, size))
    builder.Connect(signal, system.get_input_port())
    return system.get_output_port()


def _actuation(builder, tau, joints: int, loop: LoopPlan):
    """The motors' torque from the controller's: the actuation delay (the torque of a sample
    reaches the joints d periods later: a ZeroOrderHold ``actuation_delay`` for d = 1, which
    samples the controller's held output, i.e. the previous sample's torque, a DiscreteTimeDelay
    of d - 1 periods beyond), then the saturation at the effort limits (``saturation``) with
    its monitor (``effort_monitor``) and the time each joint spends at its limit
    (``time_at_limit``: a LimitClock in a sampled loop, an Integrator in a continuous one)."""
    steps = loop.actuation_steps
    if steps:
        block = (
            ZeroOrderHold(loop.period, joints)
            if steps == 1
            else DiscreteTimeDelay(loop.period, steps - 1, joints)
        )
        delay = builder.AddNamedSystem("actuation_delay", block)
        builder.Connect(tau, delay.get_input_port())
        tau = delay.get_output_port()
    if loop.effort_limits is None:
        return tau
    limits = loop.effort_limits
    saturation = builder.AddNamedSystem("saturation", Saturation(-limits, limits))
    monitor = builder.AddNamedSystem("effort_monitor", EffortMonitor(limits))
    clock = builder.AddNamedSystem(
        "time_at_limit", LimitClock(joints, loop.period) if loop.sampled else Integrator(joints)
    )
    builder.Connect(tau, saturation.get_input_port())
    builder.Connect(tau, monitor.get_input_port())
    builder.Connect(monitor.get_output_port(), clock.get_input_port())
    return saturation.get_output_port()


def learning_law(config: Config, preconditioner=None) -> LearningLaw:
    """The modifications of eq. (16) that config.network turns on. `preconditioner`: what
    network.preconditioner (probe, probe_time) asks for, measured on the closed loop
    (mm_drake.experiment.sensitivity.probe_preconditioner; mm_drake.studies.run.run_experiment
    measures it)."""
    n = config.network
    if n.preconditioner != "none" and preconditioner is None:
        raise ConfigError(
            f"network.preconditioner: {n.preconditioner!r} needs the sensitivity probes of "
            "the closed loop: run through mm_drake.studies.run.run_experiment, or pass "
            "preconditioner=mm_drake.experiment.sensitivity.probe_preconditioner(config)"
        )
    weight_scale = None
    if n.layer_rates and any(factor != 1 for factor in n.layer_rates):
        weight_scale = layer_weight_scale(network_spec(config).slices, n.layer_rates)
    return LearningLaw(
        leakage=n.leakage,
        e_modification=n.e_modification,
        dead_zone=n.dead_zone,
        weight_bound=n.weight_bound,
        schedule=n.rate_schedule,
        schedule_trials=n.rate_trials,
        preconditioner=preconditioner if n.preconditioner != "none" else None,
        weight_scale=weight_scale,
    )


def make_compensator(config: Config | Resolved, compensator=None, preconditioner=None):
    """The system in the compensator's place: `compensator` when given (a system or a callable
    of the config: mm_drake.systems.custom), else the paper's network, a baseline, your own
    (`baseline.kind: custom`), or None."""
    return _compensator(resolve(config), compensator, preconditioner)


def _compensator(resolved: Resolved, compensator, preconditioner):
    config = resolved.config
    if compensator is not None or config.baseline.kind == "custom":
        from ..systems.custom import make_custom

        return make_custom(config, compensator)
    normalization = (
        input_normalization(resolved) if config.network.normalize_inputs else (None, None)
    )
    team = resolved.team
    where = dict(
        sizes=team.sizes, q2_state=_index(team.q2_state), q2dot_state=_index(team.q2dot_state)
    )
    b = config.baseline
    if config.network.enabled:
        loop = resolved.loop
        spec, theta0 = make_network(config)
        n = config.network
        return NeuralCompensator(
            spec,
            theta0,
            n.learning_rate,
            *normalization,
            per_trial=config.network.update == "per_trial",
            **where,
            law=learning_law(config, preconditioner),
            leakage_target=theta0 if config.network.leakage_target == "initial" else None,
            sample_period=loop.period,
            anti_windup=loop.anti_windup and loop.effort_limits is not None,
        )
    if b.kind == "ilc":
        return IterativeLearningCompensator(
            config.simulation.trial_duration,
            config.simulation.publish_period,
            b.ilc_gain,
            b.ilc_window,
            sizes=team.sizes,
        )
    if b.kind == "adaptive":
        return AdaptiveCompensator(
            b.adaptive_hidden,
            b.adaptive_F,
            b.adaptive_G,
            b.adaptive_kappa,
            b.adaptive_seed,
            *normalization,
            **where,
        )
    return None


def _index(indices):
    """A run of consecutive indices as a slice (the paper's q2 = q[3:5]), else a tuple."""
    indices = tuple(indices)
    if indices == tuple(range(indices[0], indices[0] + len(indices))):
        return slice(indices[0], indices[0] + len(indices))
    return indices


def config_team(config: Config):
    """The config's system with its parameter tables: the paper's pair takes the config's
    plant_parameters and controller_parameters (Team.with_tables); a team from a description
    has its own."""
    return config.team().with_tables(
        config.plant_parameters.build(), config.controller_parameters.build()
    )


def friction_coefficients(resolved: Resolved, trial: int = 1):
    """(viscous, Coulomb) joint friction of the true plant in trial `trial`: the real loop's
    (loop.friction, constant: resolved.loop) plus the scenario's wear (growing by
    scenario.friction_growth)."""
    sc = _only_resolved(resolved, "friction_coefficients").config.scenario
    lp = resolved.loop
    k = friction_scale(trial, sc.friction_growth)
    return (
        lp.viscous + np.multiply(k, sc.friction_viscous) + np.asarray(sc.base_viscous),
        lp.coulomb + np.multiply(k, sc.friction_coulomb),
    )


def plant_parameters(config: Config, payload: float = 0.0) -> np.ndarray:
    """The true parameters of the config's system (the plant's numeric parameter): the paper's
    lumped constants (config.plant_parameters) or a team's link-pair coefficients, with a point
    mass `payload` (kg) at the held object (the common tip of the paper's pair), the masses and
    inertias times scenario.mass_scale and scenario.base_payload held in every trial."""
    sc = config.scenario
    return config_team(config).scaled_parameters(sc.mass_scale, payload + sc.base_payload)


def controller_parameters(config: Config) -> np.ndarray:
    """The model the controller believes: the nominal one, or the plant's own
    (controller_model: exact)."""
    if config.controller_model == "exact":
        return plant_parameters(config)
    return config_team(config).nominal_parameters


def initial_pose(config: Config | Resolved) -> np.ndarray:
    """q (rad) at the start of every trial: the closed chain at q2^d(0) +
    scenario.initial_offset_deg, at rest (resolve(config).start)."""
    return resolve(config).start


def trial_payload(resolved: Resolved, trial: int) -> float:
    """The payload (kg) at the held object in trial `trial`: the scenario's (from
    scenario.payload_trial on) and the trial's task's (config.tasks)."""
    sc = _only_resolved(resolved, "trial_payload").config.scenario
    scenario = sc.payload_mass if sc.payload_trial and trial >= sc.payload_trial else 0.0
    return scenario + resolved.tasks.task(trial).payload


def make_plant_and_controller(resolved: Resolved):
    """(plant, controller): the closed chain of the config's system and eq. (6) on its model;
    the plant's default state is the task's start (trial 1's pose and payload)."""
    _only_resolved(resolved, "make_plant_and_controller")
    config, team, start = resolved.config, resolved.team, resolved.start
    gains = Gains(kp=tuple(config.gains.kp), kv=tuple(config.gains.kv), kf=tuple(config.gains.kf))
    plant = CooperativePlant(
        team,
        plant_parameters(config, payload=trial_payload(resolved, 1)),
        config.simulation.baumgarte,
        start=start,
    )
    controller = CooperativeController(
        team,
        gains,
        controller_parameters(config),
        implicit_force_loop=not explicit_force_law(config),
    )
    controller.reset_guess(start)
    return plant, controller


def build_diagram(config: Config | Resolved, compensator=None, preconditioner=None):
    """The closed loop: subsystems ``plant``, ``reference``, ``estimator``, ``controller``,
    ``compensator`` (the network when ``network.enabled``, else a ``baseline``, if any; or
    `compensator`, a system or a callable of the config, in its place: mm_drake.systems.custom),
    ``force_sensor`` (when its time constant > 0), the loggers of LOGS (and v_log, weights_log),
    and exported outputs ``state``, ``lambda``, ``delta_v``, ``constraint_residual`` (and ``v``,
    ``weights``). The compensator's inputs ``state``, ``acceleration``, ``delta_v`` and
    ``reference`` are connected where it declares them. `config` may be the name of a config
    or a YAML file (mm_drake.config.schema.load_config), or a Resolved; it is resolved here
    (mm_drake.config.resolve.resolve, once per config in a process). The default context is
    the task's start: the plant at rest at `initial_pose(config)` with trial 1's parameters,
    the estimator and the force sensor at 0, the compensator's initial weights (the noise
    sources draw from Drake's default seed;
    TrialRunner seeds them from scenario.noise_seed each trial)."""
    if compensator is not None:
        config = with_given_compensator(config, compensator)
    resolved = resolve(config)  # the one step that solves the task's poses, tasks and loop
    config, team, loop = resolved.config, resolved.team, resolved.loop
    sizes = team.sizes
    builder = DiagramBuilder()
    plant_system, controller_system = make_plant_and_controller(resolved)
    plant = builder.AddNamedSystem("plant", plant_system)
    reference = builder.AddNamedSystem(
        "reference", make_reference_system(reference_parameters(resolved))
    )
    implicit = not explicit_force_law(config)
    controller = builder.AddNamedSystem("controller", controller_system)

    sc = config.scenario
    period = loop.period if loop.sampled else config.simulation.step
    measured_state = _add_noise(
        builder,
        plant.GetOutputPort("state"),
        [sc.noise_q] * sizes.joints + [sc.noise_qdot] * sizes.joints,
        "state",
        period,
    )
    if loop.counts:  # encoders
        encoders = builder.AddNamedSystem("encoders", Quantizer(sizes.joints, loop.counts))
        builder.Connect(measured_state, encoders.get_input_port())
        measured_state = encoders.get_output_port()
    measured_lambda = _add_noise(
        builder,
        plant.GetOutputPort("lambda"),
        [float(np.hypot(sc.noise_lambda, loop.force_noise))] * sizes.constraints,
        "lambda",
        period,
    )
    if loop.force_bias.any():
        bias = builder.AddNamedSystem("force_bias", ConstantVectorSource(loop.force_bias))
        biased = builder.AddNamedSystem("biased_lambda", Adder(2, sizes.constraints))
        builder.Connect(measured_lambda, biased.get_input_port(0))
        builder.Connect(bias.get_output_port(), biased.get_input_port(1))
        measured_lambda = biased.get_output_port()

    if config.estimator.kind == "kalman":
        estimator = builder.AddNamedSystem(
            "estimator",
            make_acceleration_estimator(
                config.estimator.bandwidth,
                _index(team.q2dot_state),
                sizes.state,
                sample_period=loop.period,  # 0: continuous; a sampled loop's is digital
            ),
        )
        builder.Connect(measured_state, estimator.GetInputPort("state"))
    else:  # the plant's true acceleration of q2
        select = np.eye(sizes.joints)[list(team.independent)]
        estimator = builder.AddNamedSystem("estimator", MatrixGain(select))
        builder.Connect(plant.GetOutputPort("qddot"), estimator.get_input_port())
    acceleration = estimator.get_output_port()
    if config.force_sensor.time_constant > 0:
        tf, m = config.force_sensor.time_constant, sizes.constraints
        sensor = builder.AddNamedSystem(
            "force_sensor",
            LinearSystem(A=-np.eye(m) / tf, B=np.eye(m) / tf, C=np.eye(m), D=np.zeros((m, m))),
        )
        builder.Connect(measured_lambda, sensor.get_input_port())
        measured_lambda = sensor.get_output_port()

    desired = reference.GetOutputPort("reference")
    if loop.sampled:  # what the controller reads, sampled (and delayed) every loop.period
        measured_state = _sample(builder, measured_state, sizes.state, "state", loop)
        acceleration = _sample(builder, acceleration, sizes.independent, "acceleration", loop)
        measured_lambda = _sample(builder, measured_lambda, sizes.constraints, "lambda", loop)
        hold = builder.AddNamedSystem("hold_reference", ZeroOrderHold(loop.period, sizes.reference))
        builder.Connect(desired, hold.get_input_port())
        desired = hold.get_output_port()

    motor = _actuation(builder, controller.GetOutputPort("tau"), sizes.joints, loop)
    viscous, coulomb = friction_coefficients(resolved)
    if any(viscous) or any(coulomb):  # in the true plant only
        friction = builder.AddNamedSystem("friction", JointFriction(viscous, coulomb))
        joint_torque = builder.AddNamedSystem("joint_torque", Adder(2, sizes.joints))
        builder.Connect(plant.GetOutputPort("state"), friction.GetInputPort("state"))
        builder.Connect(motor, joint_torque.get_input_port(0))
        builder.Connect(friction.GetOutputPort("tau_friction"), joint_torque.get_input_port(1))
        builder.Connect(joint_torque.get_output_port(), plant.GetInputPort("tau"))
    else:
        builder.Connect(motor, plant.GetInputPort("tau"))
    builder.Connect(measured_state, controller.GetInputPort("state"))
    builder.Connect(acceleration, controller.GetInputPort("acceleration"))
    builder.Connect(desired, controller.GetInputPort("reference"))
    if implicit:
        builder.Connect(controller.GetOutputPort("force_gain"), plant.GetInputPort("force_gain"))
        builder.Connect(plant.GetOutputPort("lambda"), controller.GetInputPort("lambda"))
    else:
        builder.Connect(measured_lambda, controller.GetInputPort("lambda"))

    logs = dict(LOGS)
    compensator = _compensator(resolved, compensator, preconditioner)
    if compensator is not None:
        builder.AddNamedSystem("compensator", compensator)
        if compensator.HasInputPort("acceleration"):
            if config.network.acceleration_input == "estimated":
                network_acceleration = acceleration
            else:  # q2ddot^d, selected from the reference
                select = np.zeros((sizes.independent, sizes.reference))
                select[:, reference_layout(sizes).q2ddot] = np.eye(sizes.independent)
                chosen = builder.AddNamedSystem("desired_acceleration", MatrixGain(select))
                builder.Connect(desired, chosen.get_input_port())
                network_acceleration = chosen.get_output_port()
        sources = {
            "state": measured_state,
            "acceleration": network_acceleration
            if compensator.HasInputPort("acceleration")
            else None,
            "delta_v": controller.GetOutputPort("delta_v"),
            "reference": desired,
            "force": measured_lambda,
        }
        if builder.HasSubsystemNamed("effort_monitor"):
            sources["at_limit"] = builder.GetSubsystemByName("effort_monitor").GetOutputPort(
                "at_limit"
            )
        for name, source in sources.items():  # by name, where the compensator declares it
            if compensator.HasInputPort(name):
                builder.Connect(source, compensator.GetInputPort(name))
        v = compensator.GetOutputPort("v")
        if loop.sampled and not getattr(compensator, "sampled", False):
            hold = builder.AddNamedSystem("hold_v", ZeroOrderHold(loop.period, sizes.joints))
            builder.Connect(v, hold.get_input_port())
            v = hold.get_output_port()
        builder.Connect(v, controller.GetInputPort("v"))
        builder.ExportOutput(compensator.GetOutputPort("v"), "v")
        logs["v_log"] = ("compensator", "v")
        if compensator.HasOutputPort("weights"):
            builder.ExportOutput(compensator.GetOutputPort("weights"), "weights")
            logs["weights_log"] = ("compensator", "weights")

    for name in ("state", "lambda", "constraint_residual"):
        builder.ExportOutput(plant.GetOutputPort(name), name)
    builder.ExportOutput(controller.GetOutputPort("delta_v"), "delta_v")
    for log_name, (system, port) in logs.items():
        source = builder.GetSubsystemByName(system).GetOutputPort(port)
        LogVectorOutput(source, builder, config.simulation.publish_period).set_name(log_name)
    plant_system.set_connections(force_gain=implicit)
    controller_system.set_connections(v=compensator is not None)
    try:
        diagram = builder.Build()
    except RuntimeError as error:
        if "algebraic loop" not in str(error) or compensator is None:
            raise
        raise ConfigError(
            "compensator: its output v depends directly on delta_v, which depends "
            "on v (an algebraic loop); declare v's prerequisites_of_calc without "
            "delta_v, or compute v from the compensator's state "
            "(mm_drake.systems.custom)"
        ) from None
    diagram.set_name("mm_drake")
    return diagram


def make_simulator(diagram, simulator_config: SimulatorConfig) -> Simulator:
    """A Simulator of `diagram` with Drake's SimulatorConfig applied: the package's own
    simulators are made here (the trials' and the open-loop plant's); tests and the benchmark
    that check a system alone make plain ones."""
    simulator = Simulator(diagram)
    ApplySimulatorConfig(simulator_config, simulator)
    return simulator
