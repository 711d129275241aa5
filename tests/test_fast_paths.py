"""Every compiled function of the simulation's inner loop equals its straightforward definition
(the numpy matrix forms of tests/oracle.py, and for the network torch autograd) at random
inputs; and the Drake systems built on them give the outputs of those definitions."""

import math

import numpy as np
import pytest

from mm_drake.chain import closed_chain, network
from mm_drake.chain.closed_chain import Gains
from mm_drake.core.trajectory import third_order_exponential
from mm_drake.paper import appendix_g, dynamics, kinematics
from mm_drake.paper.table_i import TABLE_I_ESTIMATED, TABLE_I_TRUE
from mm_drake.systems.compensator import NeuralCompensator
from mm_drake.systems.cooperative import CooperativeController, CooperativePlant
from mm_drake.systems.reference import ReferenceParameters, make_reference, set_task
from mm_drake.teams.planar import PAPER_TEAM

import oracle
from conftest import FINAL_Q2, INITIAL_Q2

PARAMETER_SETS = [TABLE_I_TRUE, TABLE_I_ESTIMATED]
GAINS = Gains(kp=(50.0, 40.0), kv=(10.0, 20.0), kf=(10.0, 5.0, 2.0))
GAIN_ARRAYS = tuple(np.asarray(g, float) for g in (GAINS.kp, GAINS.kv, GAINS.kf))


def constants(params) -> np.ndarray:
    return np.array(dynamics.parameter_constants(params))


def close(fast, reference, rtol=1e-12):
    """|fast - reference| within rtol of the largest |reference| entry."""
    fast, reference = np.asarray(fast, dtype=float), np.asarray(reference, dtype=float)
    assert fast.shape == reference.shape
    scale = max(np.abs(reference).max(), 1e-300)
    assert np.abs(fast - reference).max() <= rtol * scale, (fast, reference)


def reachable_q2(rng, n):
    """Poses on and around the paper's joint path, within robot 1's reach."""
    out = []
    while len(out) < n:
        s = rng.uniform(0, 1)
        q2 = INITIAL_Q2 + s * (FINAL_Q2 - INITIAL_Q2) + rng.uniform(-0.05, 0.05, size=2)
        try:
            kinematics.omega(q2)
        except kinematics.PoseError:
            continue
        out.append(q2)
    return out


# ---------------------------------------------------------------- dynamics and kinematics


@pytest.mark.parametrize("params", PARAMETER_SETS)
def test_bias_entries_are_the_christoffel_matrix_times_qdot(rng, params):
    """mass_matrix and bias_term are the scalar entries as arrays, checked against
    MultibodyPlant (test_dynamics_oracle.py); here h against the Christoffel C, written apart."""
    k = dynamics.parameter_constants(params)
    for _ in range(100):
        q, qdot = rng.uniform(-4, 4, 5), rng.uniform(-3, 3, 5)
        close(dynamics.bias_entries(q, qdot, k), oracle.coriolis_matrix(q, qdot, params) @ qdot)


def test_constraint_terms(rng):
    """The one-pass terms equal the array functions (themselves checked against finite
    differences in test_kinematics.py), and phi against the tips, computed apart."""
    for _ in range(100):
        q, qdot = rng.uniform(-4, 4, 5), rng.uniform(-3, 3, 5)
        jx, jy, phi, jdq = kinematics.constraint_terms(q, qdot)
        close(np.array([jx, jy, (1, 1, 1, -1, -1)]), kinematics.constraint_jacobian(q), rtol=1e-14)
        close(list(jdq) + [0.0], kinematics.constraint_bias(q, qdot))
        tip1, tip2 = kinematics.joint_positions(q)[0][-1], kinematics.joint_positions(q)[1][-1]
        close(phi, [*(tip1 - tip2), q[:3].sum() - q[3:].sum() + np.pi])


def test_omega_angles_close_the_chain(rng):
    for q2 in reachable_q2(rng, 50):
        q1 = kinematics.omega_angles(*q2.tolist())
        assert np.abs(kinematics.constraint(np.r_[q1, q2])).max() < 1e-14
    with pytest.raises(kinematics.PoseError, match="out of reach"):
        kinematics.omega_angles(0.0, 0.0)


def test_solve_equals_lapack(rng):
    for n in (3, 5, 8, 15):
        for _ in range(20):
            A, b, B = rng.normal(size=(n, n)), rng.normal(size=n), rng.normal(size=(n, 3))
            close(closed_chain.solve(A, b), np.linalg.solve(A, b), rtol=1e-9)
            close(closed_chain.solve(A, B), np.linalg.solve(A, B), rtol=1e-9)
    assert np.isnan(closed_chain.solve(np.zeros((2, 2)), np.ones(2))).all()


@pytest.mark.parametrize("params", PARAMETER_SETS)
def test_appendix_g_terms_are_the_array_functions(rng, params):
    c = constants(params)
    for _ in range(50):
        q, qdot = rng.uniform(-4, 4, 5), rng.uniform(-3, 3, 5)
        M, h, phi, J, jdq = appendix_g.terms(q, qdot, c)
        close(M, dynamics.mass_matrix(q, params), rtol=1e-15)
        close(h, dynamics.bias_term(q, qdot, params), rtol=1e-15)
        close(phi, kinematics.constraint(q), rtol=1e-15)
        close(J, kinematics.constraint_jacobian(q), rtol=1e-15)
        close(jdq, kinematics.constraint_bias(q, qdot), rtol=1e-15)


@pytest.mark.parametrize("with_gain", [False, True])
@pytest.mark.parametrize("stabilization", [0.0, 20.0])
def test_kkt_solution(rng, initial_pose, with_gain, stabilization):
    """The plant's solve (closed_chain.kkt_solution on Appendix G's terms) equals the KKT solve
    written out, on and off the manifold."""
    c = constants(TABLE_I_TRUE)
    for _ in range(50):
        q = initial_pose + rng.normal(scale=0.05, size=5)
        qdot, tau = rng.normal(size=5), rng.normal(scale=5, size=5)
        G = rng.normal(scale=0.5, size=(5, 3)) if with_gain else np.zeros((5, 3))
        qddot, lam = oracle.constrained_dynamics(
            q, qdot, tau, TABLE_I_TRUE, G if with_gain else None, stabilization
        )
        fast = appendix_g.plant_solution(q, qdot, tau, G, c, stabilization)
        close(fast, np.concatenate([qddot, lam]), rtol=1e-10)
        out = appendix_g.plant_outputs(np.r_[q, qdot], tau, G, c, stabilization)
        close(out, np.concatenate([qddot, lam, tau - G @ lam, qdot, qddot]), rtol=1e-10)


# ---------------------------------------------------------------- control law


def random_controller_inputs(rng, q2):
    return dict(
        q2=q2,
        q2dot=rng.normal(size=2),
        q2ddot=rng.normal(size=2),
        q2_d=q2 + rng.normal(scale=0.05, size=2),
        q2dot_d=rng.normal(size=2),
        q2ddot_d=rng.normal(size=2),
        v=rng.normal(scale=3, size=5),
        lambda_=rng.normal(scale=3, size=3),
        lambda_d=rng.normal(scale=3, size=3),
    )


def reference_input(s):
    """The controller's ``reference`` input (9) from the named desired signals of `s`."""
    return np.r_[s["q2_d"], s["q2dot_d"], s["q2ddot_d"], s["lambda_d"]]


def oracle_control(s):
    """(tau_ff, G, Delta_v) of eqs. (6) and (7) in matrix form."""
    model = oracle.reduced_model(s["q2"], s["q2dot"], TABLE_I_ESTIMATED)
    a = oracle.commanded_acceleration(
        model, GAINS, s["q2"], s["q2dot"], s["q2_d"], s["q2dot_d"], s["q2ddot_d"], s["v"]
    )
    tau, G = oracle.torque_and_force_gain(model, GAINS, a, s["lambda_d"])
    delta_v = oracle.control_error(
        model,
        GAINS,
        s["q2"],
        s["q2dot"],
        s["q2ddot"],
        s["q2_d"],
        s["q2dot_d"],
        s["q2ddot_d"],
        s["lambda_"],
        s["lambda_d"],
    )
    return model, tau, G, delta_v


def test_control_law(rng):
    """The compiled reduced model, eq. (6) and eq. (7) (closed_chain on Appendix G's terms)
    against their matrix forms."""
    c = constants(TABLE_I_ESTIMATED)
    for q2 in reachable_q2(rng, 50):
        s = random_controller_inputs(rng, q2)
        model, tau, G, delta_v = oracle_control(s)
        x = np.r_[kinematics.closed_chain_pose(q2), np.zeros(3), s["q2dot"]]
        status, tau_fast, G_fast, Mr, J1 = appendix_g.controller_model(
            x, reference_input(s), s["v"], c, *GAIN_ARRAYS, 1e-6
        )
        assert status == kinematics.OMEGA_OK
        close(Mr, model.M_reduced)
        close(J1, model.J1, rtol=1e-14)
        close(tau_fast, tau)
        close(G_fast, G)
        close(
            closed_chain.controller_error(
                Mr,
                J1,
                appendix_g.INDEPENDENT,
                *GAIN_ARRAYS,
                x,
                reference_input(s),
                s["q2ddot"],
                s["lambda_"],
            ),
            delta_v,
            rtol=1e-10,
        )
    bad = np.zeros(10)  # q2 = 0: out of robot 1's reach
    assert (
        appendix_g.controller_model(bad, np.zeros(9), np.zeros(5), c, *GAIN_ARRAYS, 1e-6)[0]
        == kinematics.OMEGA_OUT_OF_REACH
    )


# ---------------------------------------------------------------- network

SPECS = [
    network.make_spec([20, 20], 1.0, [15.0, 14.0, 13.0, 12.0, 11.0], True),
    network.make_spec([20, 20], 1.0, [30.0, 25.0, 5.0, 30.0, 25.0], False),
    network.make_spec([7, 9], 0.5, [15.0] * 5, True),
    network.make_spec([50, 50], 1.0, [15.0] * 5, True),
]


def needs_torch():
    """torch, or the test skips: pyproject.toml installs it on Python 3.11 only (the CPU build on
    disk; elsewhere a plain request pulls a multi-GB CUDA build)."""
    return pytest.importorskip(
        "torch",
        reason="torch is not installed (a dependency on Python 3.11 only, pyproject.toml): "
        "the comparison with torch's autograd runs in the 3.11 lane",
    )


def torch_reference(spec, theta, z, delta_v, learning_rate):
    """v and lambda_n (dv/dTheta)^T Delta_v by torch autograd on the torch network."""
    torch = needs_torch()

    net = network.TorchNetwork(spec, theta)
    v = net(torch.as_tensor(z))
    grads = torch.autograd.grad(v @ torch.as_tensor(delta_v), net.parameters())
    rate = np.concatenate([gr.numpy().reshape(-1) for gr in grads]) * learning_rate
    return v.detach().numpy(), rate


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: f"{s.sizes}-b{int(s.biases)}")
def test_network_evaluator_equals_torch_autograd(rng, spec):
    """The simulation's network (compiled forward pass and backpropagation) against the torch
    definition: v and eq. (16)'s rate by autograd."""
    evaluator = network.NetworkEvaluator(spec)
    for _ in range(5):
        theta = rng.normal(scale=0.4, size=spec.size)
        z, delta_v = rng.normal(size=6), rng.normal(size=5)
        v_torch, rate_torch = torch_reference(spec, theta, z, delta_v, 5e-4)
        v, trace = evaluator.forward(theta, z)
        close(v, v_torch, rtol=1e-13)
        close(evaluator.weight_rate(theta, trace, delta_v, 5e-4), rate_torch, rtol=1e-12)


# ---------------------------------------------------------------- the systems


def fix_inputs(system, context, values):
    for name, value in values.items():
        system.GetInputPort(name).FixValue(context, np.asarray(value, dtype=float))


def test_reference_outputs(rng):
    task = ReferenceParameters.of_task(
        INITIAL_Q2, [FINAL_Q2], [0.0], [0.0, 1.0, -2.0], [5.0, 0.0, 0.5], 5.0
    )
    reference = make_reference(task)
    context = reference.CreateDefaultContext()
    for t in np.r_[0.0, rng.uniform(0, 3, 30)]:
        context.SetTime(t)
        y, ydot, yddot = third_order_exponential(t, INITIAL_Q2, FINAL_Q2, 5.0)
        lam = third_order_exponential(t, [0.0, 1.0, -2.0], [5.0, 0.0, 0.5], 5.0)[0]
        close(
            reference.GetOutputPort("reference").Eval(context),
            np.r_[y, ydot, yddot, lam],
            rtol=1e-14,
        )


def _via_path(t, start, poses, starts, alpha):
    """A slower, readable form of a path through via-points: the exponential of each segment
    (third_order_exponential from 0 to its step), shifted to its start, summed; zero before."""
    points = [np.asarray(start, float), *(np.asarray(p, float) for p in poses)]
    total = [np.array(points[0]), np.zeros(len(start)), np.zeros(len(start))]
    for a, b, t_j in zip(points[:-1], points[1:], starts):
        if t >= t_j:
            parts = third_order_exponential(t - t_j, np.zeros(len(a)), b - a, alpha)
            total = [x + y for x, y in zip(total, parts)]
    return total


def test_a_reference_through_via_points_and_a_task_set_per_trial(rng):
    """The reference built for one task follows another once set_task gives it: q2 through two
    via-points (three segments, at 0, 0.7 and 1.3 s), its derivatives, and lambda^d."""
    built = ReferenceParameters.of_task(
        INITIAL_Q2, [FINAL_Q2, FINAL_Q2, FINAL_Q2], [0.0, 0.7, 1.3], [0.0] * 3, [5.0, 0, 0], 5.0
    )
    poses = [np.radians([80.0, 40.0]), np.radians([75.0, 50.0]), np.radians([72.0, 58.0])]
    starts = [0.0, 0.7, 1.3]
    task = ReferenceParameters.of_task(INITIAL_Q2, poses, starts, [0.0] * 3, [7.0, 1, 0], 4.0)
    reference = make_reference(built)
    context = reference.CreateDefaultContext()
    set_task(reference, context, built, task)
    port = reference.GetOutputPort("reference")
    for t in np.r_[0.0, 0.7, 1.3, rng.uniform(0, 3, 30)]:
        context.SetTime(t)
        y, ydot, yddot = _via_path(t, INITIAL_Q2, poses, starts, 4.0)
        lam = third_order_exponential(t, [0.0] * 3, [7.0, 1.0, 0.0], 4.0)[0]
        np.testing.assert_allclose(port.Eval(context), np.r_[y, ydot, yddot, lam], 1e-12, 1e-13)
    with pytest.raises(ValueError, match="another segment count"):
        set_task(
            reference,
            context,
            built,
            ReferenceParameters.of_task(INITIAL_Q2, [FINAL_Q2], [0.0], [0.0] * 3, [5.0, 0, 0], 5.0),
        )


def test_plant_outputs(rng, initial_pose):
    plant = CooperativePlant(PAPER_TEAM, constants(TABLE_I_TRUE))
    context = plant.CreateDefaultContext()
    for with_gain in (False, True):
        q = initial_pose + rng.normal(scale=0.01, size=5)
        qdot, tau = rng.normal(size=5), rng.normal(scale=5, size=5)
        G = rng.normal(scale=0.5, size=(5, 3)) if with_gain else None
        plant.SetPose(context, q, qdot)
        fix_inputs(plant, context, {"tau": tau} | ({"force_gain": G.ravel()} if with_gain else {}))
        qddot, lam = oracle.constrained_dynamics(q, qdot, tau, TABLE_I_TRUE, G)
        close(plant.GetOutputPort("qddot").Eval(context), qddot, rtol=1e-10)
        close(plant.GetOutputPort("lambda").Eval(context), lam, rtol=1e-10)
        close(
            plant.GetOutputPort("tau_applied").Eval(context),
            tau if G is None else tau - G @ lam,
            rtol=1e-10,
        )
        close(
            plant.GetOutputPort("constraint_residual").Eval(context),
            kinematics.constraint(q),
            rtol=1e-14,
        )
        close(plant.EvalTimeDerivatives(context).CopyToVector(), np.r_[qdot, qddot], rtol=1e-10)


@pytest.mark.parametrize("implicit", [True, False])
def test_controller_outputs(rng, implicit):
    controller = CooperativeController(
        PAPER_TEAM, GAINS, constants(TABLE_I_ESTIMATED), implicit_force_loop=implicit
    )
    context = controller.CreateDefaultContext()
    for q2 in reachable_q2(rng, 5):
        s = random_controller_inputs(rng, q2)
        q = kinematics.closed_chain_pose(q2)
        state = np.r_[q + rng.normal(scale=1e-3, size=5), rng.normal(size=3), s["q2dot"]]
        state[3:5] = q2
        fix_inputs(
            controller,
            context,
            {
                "state": state,
                "acceleration": s["q2ddot"],
                "lambda": s["lambda_"],
                "v": s["v"],
                "reference": reference_input(s),
            },
        )
        _, tau, G, delta_v = oracle_control(s)
        if not implicit:
            tau = tau - G @ s["lambda_"]
        close(controller.GetOutputPort("tau").Eval(context), tau)
        close(controller.GetOutputPort("force_gain").Eval(context), G.ravel())
        close(controller.GetOutputPort("delta_v").Eval(context), delta_v, rtol=1e-10)


def test_controller_without_v_input(rng):
    controller = CooperativeController(PAPER_TEAM, GAINS, constants(TABLE_I_ESTIMATED))
    context = controller.CreateDefaultContext()
    q2 = reachable_q2(rng, 1)[0]
    s = random_controller_inputs(rng, q2) | {"v": np.zeros(5)}
    fix_inputs(
        controller,
        context,
        {
            "state": np.r_[kinematics.closed_chain_pose(q2), np.zeros(3), s["q2dot"]],
            "acceleration": s["q2ddot"],
            "lambda": s["lambda_"],
            "reference": reference_input(s),
        },
    )
    close(controller.GetOutputPort("tau").Eval(context), oracle_control(s)[1])


@pytest.mark.parametrize("spec", SPECS[:3], ids=lambda s: f"{s.sizes}-b{int(s.biases)}")
def test_compensator_outputs(rng, spec):
    theta = rng.normal(scale=0.4, size=spec.size)
    centre, half = rng.normal(size=6), rng.uniform(0.5, 2.0, size=6)
    compensator = NeuralCompensator(spec, theta, 5e-4, centre, half)
    context = compensator.CreateDefaultContext()
    state, accel, delta_v = rng.normal(size=10), rng.normal(size=2), rng.normal(size=5)
    fix_inputs(compensator, context, {"state": state, "acceleration": accel, "delta_v": delta_v})
    z = (np.r_[state[3:5], state[8:10], accel] - centre) / half
    close(compensator.inputs(context), z, rtol=1e-14)
    v, rate = torch_reference(spec, theta, z, delta_v, 5e-4)
    close(compensator.GetOutputPort("v").Eval(context), v, rtol=1e-13)
    close(compensator.EvalTimeDerivatives(context).CopyToVector(), rate, rtol=1e-12)
    assert math.isclose(
        float(np.abs(compensator.GetOutputPort("weights").Eval(context) - theta).max()), 0.0
    )


@pytest.mark.parametrize("seed", [0, 1, 12345, 2**32 - 1])
def test_initial_weights_are_torchs_draws(seed):
    """network.initial_weights draws without torch exactly what torch.rand draws."""
    torch = needs_torch()

    spec = network.make_spec([20, 7], 1.0, [15.0] * 5, True)
    theta = network.initial_weights(spec, "glorot", [1.0, 0.5, 0.2], seed)
    generator = torch.Generator().manual_seed(seed)
    for (w, b), (o, i), s in zip(spec.slices, spec.layer_shapes, [1.0, 0.5, 0.2]):
        draw = torch.rand(o * i, generator=generator, dtype=torch.float64).numpy()
        np.testing.assert_array_equal(theta[w], (2 * draw - 1) * (s * np.sqrt(6.0 / (i + o))))
        np.testing.assert_array_equal(theta[b], 0.0)
