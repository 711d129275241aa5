"""The robust modifications of eq. (16) (mm_drake.chain.learning_law) against hand computations, and
the compensator with every option off against eq. (16) itself."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from mm_drake.chain import learning_law as ll
from mm_drake.chain.network import NetworkEvaluator, initial_weights, make_spec
from mm_drake.config.schema import ConfigError, load_config
from mm_drake.core.layout import PAPER
from mm_drake.diagram.closed_loop import learning_law, make_compensator
from mm_drake.systems.compensator import NeuralCompensator

# D = d(Delta_v)/dv of the nominal closed loop averaged over the trial (docs/AMBITION.md,
# `mm-drake sensitivity`): its symmetric part has a positive eigenvalue.
D_MEASURED = np.array(
    [
        [-0.37, 0.311, 0.011, 0.612, 0.274],
        [-1.484, -1.772, -0.037, -1.088, -0.528],
        [1.229, 0.633, -0.97, 0.944, 0.451],
        [0.012, 0.002, -0.001, -0.965, 0.013],
        [-0.197, -0.077, 0.002, -0.354, -1.14],
    ]
)


def small_network(seed=0, outputs=PAPER.joints):
    spec = make_spec([8, 7], 1.0, [3.0] * outputs, biases=True, inputs=PAPER.network_inputs)
    theta = initial_weights(spec, "glorot", [1.0, 1.0, 1.0], seed)
    return spec, theta


# ---------------------------------------------------------------- each modification by hand


def test_sigma_leakage_is_minus_sigma_theta():
    theta, ref = np.array([1.0, -2.0, 0.5]), np.array([0.5, 0.0, 0.0])
    assert np.array_equal(ll.sigma_leakage(theta, ref, 0.25), [-0.125, 0.5, -0.125])


def test_e_leakage_scales_with_the_error_norm():
    theta, ref = np.array([2.0, -1.0]), np.zeros(2)
    delta_v = np.array([3.0, 4.0])  # |Delta_v| = 5
    # -lambda kappa |Delta_v| Theta = -0.1 * 0.2 * 5 * Theta
    np.testing.assert_allclose(ll.e_leakage(theta, ref, delta_v, 0.2, 0.1), [-0.2, 0.1], rtol=1e-15)
    assert not ll.e_leakage(theta, ref, np.zeros(2), 0.2, 0.1).any()


def test_dead_zone_is_zero_inside_and_shrinks_by_the_width_outside():
    assert not ll.dead_zone([0.3, -0.4], 0.5).any()  # |e| = 0.5: on the edge
    assert not ll.dead_zone([0.1, 0.2], 0.5).any()
    assert not ll.dead_zone([0.24, 0.32], 0.5).any()  # |e| = 0.4, inside
    e = ll.dead_zone([3.0, -4.0], 1.0)  # |e| = 5 -> 4, same direction
    np.testing.assert_allclose(e, [2.4, -3.2], rtol=1e-15)
    # continuous across the edge
    assert np.linalg.norm(ll.dead_zone([0.5 + 1e-9, 0.0], 0.5)) < 2e-9


def test_projection_removes_only_the_outward_part_on_the_sphere():
    theta = np.array([3.0, 4.0])  # |Theta| = 5 = M
    outward = np.array([1.0, 1.0])
    projected = ll.project_rate(theta, outward, 5.0)
    assert abs(projected @ theta) < 1e-14  # tangent: the norm holds
    np.testing.assert_allclose(projected, outward - (7.0 / 25.0) * theta, rtol=1e-15)
    inward = -outward
    assert np.array_equal(ll.project_rate(theta, inward, 5.0), inward)
    assert np.array_equal(ll.project_rate(0.5 * theta, outward, 5.0), outward)  # inside


def test_projection_keeps_the_norm_at_the_bound():
    """Theta' = Proj(c) for a constant c pointing out: the norm climbs to M and stays there
    (explicit Euler, step 1e-3: it overshoots by O(step) at most)."""
    theta, push, bound = np.array([0.1, 0.2, -0.1]), np.array([1.0, 2.0, 0.5]), 2.0
    norms = []
    for _ in range(5000):
        theta = theta + 1e-3 * ll.project_rate(theta, push, bound)
        norms.append(np.linalg.norm(theta))
    assert max(norms) < bound * (1 + 1e-3)
    assert norms[-1] > bound * (1 - 1e-3)
    assert np.array_equal(ll.project_weights(np.array([6.0, 8.0]), 5.0), [3.0, 4.0])
    assert np.array_equal(ll.project_weights(np.array([0.6, 0.8]), 5.0), [0.6, 0.8])


@pytest.mark.parametrize(
    "schedule, trial, expected",
    [
        ("constant", 1, 1e-3),
        ("constant", 400, 1e-3),
        ("harmonic", 1, 1e-3),
        ("harmonic", 51, 5e-4),
        ("harmonic", 101, 1e-3 / 3),
        ("exponential", 1, 1e-3),
        ("exponential", 51, 5e-4),
        ("exponential", 101, 2.5e-4),
    ],
)
def test_schedule_gives_the_stated_rate(schedule, trial, expected):
    assert ll.scheduled_rate(1e-3, trial, schedule, 50.0) == pytest.approx(expected, rel=1e-14)


def test_gauss_newton_preconditioner_of_minus_identity_is_eq16():
    assert np.array_equal(ll.gauss_newton_preconditioner(-np.eye(3)), np.eye(3))


# ---------------------------------------------------------------- descent


def _error_squared(evaluator, theta, z, eta, D):
    v, _ = evaluator.forward(theta, z)
    delta_v = eta + D @ v
    return float(delta_v @ delta_v), delta_v


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_preconditioned_update_is_a_descent_direction_where_eq16_is_not(seed):
    """Where Delta_v = eta + D v with the measured constant D: the rate of eq. (16) with P = -D^T
    lowers |Delta_v|^2 to first order, at the rate -2 lambda |(dv/dTheta)^T D^T Delta_v|^2
    (finite difference); eq. (16) itself (P = I) raises it for an error along the positive
    eigenvector of D's symmetric part."""
    spec, theta = small_network(seed)
    theta = theta + 0.3 * np.random.default_rng(seed).standard_normal(theta.size)
    evaluator = NetworkEvaluator(spec)
    rng = np.random.default_rng(10 + seed)
    z = rng.uniform(-1, 1, PAPER.network_inputs)
    v, trace = evaluator.forward(theta, z)
    # an eta that puts Delta_v along the eigenvector of (D + D^T)/2 with eigenvalue > 0
    _, vectors = np.linalg.eigh(0.5 * (D_MEASURED + D_MEASURED.T))
    eta = 2.0 * vectors[:, -1] - D_MEASURED @ v
    f0, delta_v = _error_squared(evaluator, theta, z, eta, D_MEASURED)
    rate = 1e-2
    P = ll.gauss_newton_preconditioner(D_MEASURED)
    law = ll.LearningLaw(preconditioner=P)
    direction = law.rate(
        theta, 0 * theta, delta_v, lambda e: evaluator.weight_rate(theta, trace, e, rate), rate
    )
    h = 1e-6
    slope = (_error_squared(evaluator, theta + h * direction, z, eta, D_MEASURED)[0] - f0) / h
    g = evaluator.weight_rate(theta, trace, D_MEASURED.T @ delta_v, 1.0)
    assert slope < 0
    assert slope == pytest.approx(-2 * rate * (g @ g), rel=1e-4)
    plain = evaluator.weight_rate(theta, trace, delta_v, rate)
    slope16 = (_error_squared(evaluator, theta + h * plain, z, eta, D_MEASURED)[0] - f0) / h
    assert slope16 > 0


# ---------------------------------------------------------------- in the compensator


def _compensator_context(compensator, delta_v, z_state, acceleration):
    context = compensator.CreateDefaultContext()
    compensator.GetInputPort("state").FixValue(context, z_state)
    compensator.GetInputPort("acceleration").FixValue(context, acceleration)
    compensator.GetInputPort("delta_v").FixValue(context, delta_v)
    return context


def _inputs(seed=3):
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(-1, 1, PAPER.state),
        rng.uniform(-1, 1, PAPER.independent),
        rng.uniform(-2, 2, PAPER.joints),
    )


def test_every_option_off_is_eq16_exactly():
    """The working config's compensator: its rate is the evaluator's eq. (16) to the bit,
    and so is a non-plain law whose options change nothing at trial 1 (a schedule)."""
    config = load_config("working")
    assert learning_law(config).plain
    compensator = make_compensator(config)
    state, acceleration, delta_v = _inputs()
    context = _compensator_context(compensator, delta_v, state, acceleration)
    theta = context.get_continuous_state_vector().CopyToVector()
    z = compensator.inputs(context)
    evaluator = NetworkEvaluator(compensator.spec)
    _, trace = evaluator.forward(theta, z)
    expected = evaluator.weight_rate(theta, trace, delta_v, config.network.learning_rate)
    derivatives = compensator.EvalTimeDerivatives(context).CopyToVector()
    assert np.array_equal(derivatives, expected)
    scheduled = make_compensator(load_config("working", ["network.rate_schedule=harmonic"]))
    assert not scheduled.law.plain
    context = _compensator_context(scheduled, delta_v, state, acceleration)
    scheduled.start_trial(context, 1)
    assert np.array_equal(scheduled.EvalTimeDerivatives(context).CopyToVector(), expected)


def test_start_trial_sets_the_scheduled_rate_in_the_context():
    config = load_config("working", ["network.rate_schedule=exponential", "network.rate_trials=10"])
    compensator = make_compensator(config)
    state, acceleration, delta_v = _inputs()
    context = _compensator_context(compensator, delta_v, state, acceleration)
    base = compensator.EvalTimeDerivatives(context).CopyToVector()
    compensator.start_trial(context, 21)
    assert compensator.trial_rate(context) == pytest.approx(8e-3 / 4, rel=1e-14)
    np.testing.assert_allclose(
        compensator.EvalTimeDerivatives(context).CopyToVector(), base / 4, rtol=1e-12, atol=1e-18
    )


def test_sigma_leakage_decays_the_weights_at_the_stated_rate_in_a_simulator():
    """With Delta_v = 0 and leakage sigma, Theta(t) = Theta_0 exp(-sigma t) (target zero) or
    stays at Theta_0 (target: the initial weights)."""
    spec = make_spec([20, 20], 1.0, [15.0] * PAPER.joints, biases=True)
    theta0 = initial_weights(spec, "glorot", [1.0, 1.0, 1.0], 0)
    state, acceleration, _ = _inputs()
    for target, expected in ((None, theta0 * math.exp(-0.5 * 2.0)), (theta0, theta0)):
        compensator = NeuralCompensator(
            spec, theta0, 1e-3, law=ll.LearningLaw(leakage=0.5), leakage_target=target
        )
        builder = DiagramBuilder()
        builder.AddSystem(compensator)
        diagram = builder.Build()
        simulator = Simulator(diagram)
        context = compensator.GetMyMutableContextFromRoot(simulator.get_mutable_context())
        compensator.GetInputPort("state").FixValue(context, state)
        compensator.GetInputPort("acceleration").FixValue(context, acceleration)
        compensator.GetInputPort("delta_v").FixValue(context, np.zeros(PAPER.joints))
        simulator.get_mutable_integrator().set_target_accuracy(1e-10)
        simulator.AdvanceTo(2.0)
        theta = context.get_continuous_state_vector().CopyToVector()
        np.testing.assert_allclose(theta, expected, rtol=1e-7, atol=1e-12)


def test_per_trial_projection_puts_the_weights_on_the_ball():
    config = load_config("working", ["network.update=per_trial", "network.weight_bound=3.0"])
    compensator = make_compensator(config)
    state, acceleration, delta_v = _inputs()
    context = _compensator_context(compensator, delta_v, state, acceleration)
    n = compensator.spec.size
    x = context.get_continuous_state_vector().CopyToVector()
    x[n:] = 10.0  # an accumulated change that leaves the ball
    context.SetContinuousState(x)
    compensator.end_trial(context, None, None)
    after = context.get_continuous_state_vector().CopyToVector()
    assert np.linalg.norm(after[:n]) == pytest.approx(3.0, rel=1e-14)
    assert not after[n:].any()


def test_probe_preconditioner_is_minus_the_measured_sensitivity_transposed():
    from mm_drake.experiment.sensitivity import control_error_sensitivity, probe_preconditioner

    config = load_config("working", ["network.preconditioner=probe"])
    D, _, _ = control_error_sensitivity(config)
    P = probe_preconditioner(config)
    np.testing.assert_array_equal(learning_law(config, P).preconditioner, -D.T)
    with pytest.raises(ConfigError, match="network.preconditioner: 'probe' needs"):
        learning_law(config)  # nobody measured it


@pytest.mark.parametrize(
    "item, words",
    [
        ("network.leakage=-1", "network.leakage: must be in [0, 1000], got -1"),
        ("network.rate_schedule=cosine", "network.rate_schedule: must be one of constant"),
        ("network.rate_trials=0", "network.rate_trials: must be in (0"),
        ("network.preconditioner=oracle", "network.preconditioner: must be one of none"),
        ("network.dead_zone=.nan", "network.dead_zone: must be a finite number"),
        ("network.leakage_target=seed", "network.leakage_target: must be one of zero"),
    ],
)
def test_bad_law_settings_name_the_field(item, words):
    with pytest.raises(ConfigError) as error:
        load_config("working", [item])
    assert words in str(error.value)


def test_the_runner_gives_the_compensator_its_trial_number():
    from mm_drake.studies.run import TrialRunner

    config = load_config(
        "working",
        [
            "network.rate_schedule=harmonic",
            "network.rate_trials=2",
            "simulation.trial_duration=0.02",
        ],
    )
    runner = TrialRunner(config)
    context = runner.compensator.GetMyMutableContextFromRoot(runner.context)
    for trial in (1, 2, 3):
        runner.run_trial(trial)
        assert runner.compensator.trial_rate(context) == pytest.approx(
            8e-3 / (1 + (trial - 1) / 2), rel=1e-14
        )


def test_layer_rates_scale_each_layers_part_of_the_rate():
    """layer_rates [a, b, c]: the gradient term of each layer's weights (and biases) times its
    factor, the rest of eq. (16) unchanged."""
    config = load_config("working", ["network.layer_rates=[2.0, 3.0, 0.5]"])
    law = learning_law(config)
    spec = make_compensator(config).spec
    for (w, b), factor in zip(spec.slices, (2.0, 3.0, 0.5)):
        assert (law.weight_scale[w] == factor).all() and (law.weight_scale[b] == factor).all()
    plain = make_compensator(load_config("working"))
    scaled = make_compensator(config)
    state, acceleration, delta_v = _inputs()
    expected = plain.EvalTimeDerivatives(
        _compensator_context(plain, delta_v, state, acceleration)
    ).CopyToVector()
    got = scaled.EvalTimeDerivatives(
        _compensator_context(scaled, delta_v, state, acceleration)
    ).CopyToVector()
    np.testing.assert_array_equal(got, expected * law.weight_scale)
    assert learning_law(load_config("working", ["network.layer_rates=[1, 1, 1]"])).plain
    with pytest.raises(ConfigError, match="network.layer_rates: must be empty or have 3 values"):
        load_config("working", ["network.layer_rates=[1, 2]"])


def test_projection_ball_is_centred_on_the_initial_weights_when_asked():
    """leakage_target: initial: |Theta - Theta_0| <= M, in the rate (on the sphere the outward
    part goes) and at a per-trial update."""
    config = load_config(
        "working",
        ["network.update=per_trial", "network.weight_bound=0.5", "network.leakage_target=initial"],
    )
    compensator = make_compensator(config)
    state, acceleration, delta_v = _inputs()
    context = _compensator_context(compensator, delta_v, state, acceleration)
    n = compensator.spec.size
    theta0 = context.get_continuous_state_vector().CopyToVector()[:n]
    x = np.concatenate([theta0, np.full(n, 0.1)])
    context.SetContinuousState(x)
    compensator.end_trial(context, None, None)
    theta = context.get_continuous_state_vector().CopyToVector()[:n]
    assert np.linalg.norm(theta - theta0) == pytest.approx(0.5, rel=1e-12)
    np.testing.assert_allclose(
        (theta - theta0) / np.linalg.norm(theta - theta0), np.full(n, 1 / math.sqrt(n)), rtol=1e-12
    )
    law = ll.LearningLaw(weight_bound=0.5)
    on_sphere = theta0 + 0.5 * np.eye(n)[0]
    rate = law.rate(on_sphere, theta0, delta_v, lambda e: np.eye(n)[0] + np.eye(n)[1], 1.0)
    np.testing.assert_array_equal(rate, np.eye(n)[1])


def test_robust_config_rate_is_its_law():
    """`robust`: eq. (16) at 9e-6 times (100, 100, 1) per layer, inside its projection ball."""
    config = load_config("robust")
    compensator = make_compensator(config)
    law = compensator.law
    assert law.weight_bound == 2.0 and not law.plain
    state, acceleration, delta_v = _inputs()
    context = _compensator_context(compensator, delta_v, state, acceleration)
    theta = context.get_continuous_state_vector().CopyToVector()
    evaluator = NetworkEvaluator(compensator.spec)
    _, trace = evaluator.forward(theta, compensator.inputs(context))
    expected = evaluator.weight_rate(theta, trace, delta_v, 9e-6) * law.weight_scale
    np.testing.assert_array_equal(compensator.EvalTimeDerivatives(context).CopyToVector(), expected)
    assert set(law.weight_scale) == {100.0, 1.0}


def test_run_experiment_runs_a_probe_config_with_the_measured_preconditioner():
    """run_experiment measures what network.preconditioner asks for and hands it to the
    diagram: trial 1 equals a runner given probe_preconditioner(config) by hand, and differs
    from one given eq. (16)'s P = I."""
    from mm_drake.experiment.sensitivity import probe_preconditioner
    from mm_drake.experiment.trial_runner import TrialRunner
    from mm_drake.studies.run import run_experiment

    # working+probe leaves the workspace at t = 0.16 s (docs/AMBITION.md): 0.1 s trials
    config = load_config(
        "working", ["network.preconditioner=probe", "trials=1", "simulation.trial_duration=0.1"]
    )
    (row,) = run_experiment(config)
    by_hand = TrialRunner(config, None, None, probe_preconditioner(config)).run_trial(1)
    identity = TrialRunner(config, None, None, np.eye(PAPER.joints)).run_trial(1)
    assert row["mu"] == by_hand.metrics()["mu"]
    assert abs(row["mu"] - identity.metrics()["mu"]) > 1e-6 * row["mu"]
