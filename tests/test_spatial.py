"""Arms in 3D from model files (mm_drake.teams.spatial): the grasp constraints' J and Jdot qdot
against
finite differences, Omega and the reduced model of eq. (3) against finite differences and the
full plant, Baumgarte's pull on the orientation error, the plant alone against Drake's discrete
MultibodyPlant holding the grasp with a weld constraint (SAP) and against the energy balance
under gravity, the nominal model's factors, and bad descriptions (one line each)."""

import math
import pathlib

import numpy as np
import pytest
import yaml
from pydrake.systems.analysis import Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from mm_drake.chain import closed_chain
from mm_drake.config.resolve import resolve
from mm_drake.config.schema import ConfigError, load_config
from mm_drake.diagram.closed_loop import make_simulator
from mm_drake.studies.run import run_experiment
from mm_drake.systems.cooperative import CooperativePlant
from mm_drake.teams.description import TEAM_DIR
from mm_drake.teams.planar import load_team
from mm_drake.teams.spatial import (
    INERTIAL_SIZE,
    SpatialTeam,
    build_model,
    orientation_error,
    orientation_rate_matrix,
)

START_Q2 = np.radians([0.0, 11.3, 100.0, 0.0, -21.3, 0.0])
MOVED_Q2 = np.radians([10.0, 20.0, 88.0, 8.0, -12.0, 6.0])


@pytest.fixture(scope="module")
def team() -> SpatialTeam:
    return load_team("spatial-pair")


def rotation(axis_angle) -> np.ndarray:
    """Rodrigues' formula."""
    axis_angle = np.asarray(axis_angle, float)
    angle = np.linalg.norm(axis_angle)
    k = axis_angle / angle
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def test_the_orientation_error_is_sine_of_the_angle_times_the_axis(rng):
    """e(R) = 1/2 vee(R - R^T) = sin(angle) axis, and d/dt e = E(R) w for R' = [w x] R."""
    axis_angle = np.array([0.3, -0.5, 0.2])
    R = rotation(axis_angle)
    angle = np.linalg.norm(axis_angle)
    assert np.allclose(
        orientation_error(R), math.sin(angle) * axis_angle / angle, rtol=0, atol=1e-15
    )
    w, dt = rng.standard_normal(3), 1e-6
    rate = (orientation_error(rotation(w * dt) @ R) - orientation_error(rotation(-w * dt) @ R)) / (
        2 * dt
    )
    assert np.allclose(rate, orientation_rate_matrix(R) @ w, rtol=0, atol=1e-9)


def test_bases_and_joint_axes_as_the_model_and_description_say(team):
    """Forward kinematics by hand from arm6.urdf (joint offsets 0.10, 0.16, 0.40, 0.32, 0.10,
    0.08 m along z, the grasp 0.05 m above the flange roll) and the bases (+-0.75 m, the right
    one turned by 180 deg about z): the grasp frames' origins at three poses."""

    def grasps(q):
        return [points[-1] for points in team.arm_points(q)]

    q = np.zeros(12)
    for point, x in zip(grasps(q), (-0.75, 0.75)):
        np.testing.assert_allclose(point, [x, 0.0, 1.21], atol=1e-12)
    q[[1, 7]] = np.pi / 2  # both shoulders lifted: the arms point along their base's x
    for point, x in zip(grasps(q), (0.2, -0.2)):
        np.testing.assert_allclose(point, [x, 0.0, 0.26], atol=1e-12)
    q[0] = np.pi / 2  # the left shoulder panned: the left arm points along y
    np.testing.assert_allclose(grasps(q)[0], [-0.75, 0.95, 0.26], atol=1e-12)


@pytest.mark.parametrize("offset", [0.0, 0.05, 0.3], ids=["closed", "off-by-0.05", "off-by-0.3"])
def test_grasp_terms_against_finite_differences(team, rng, offset):
    """J = dphi/dq by central differences, Jdot qdot = d^2/dt^2 phi(q + t qdot) by second
    differences, at the closed start pose and at poses that break the grasp (position and
    orientation) by up to 0.3 rad per joint."""
    q = team.closed_chain_pose(START_Q2) + offset * rng.standard_normal(12)
    qdot = rng.standard_normal(12)
    _, _, phi, J, jdq = team.terms(q, qdot, team.true_parameters)
    if offset:
        assert np.abs(phi[3:]).max() > 0.01  # the orientation error is not small
    step = 1e-6
    J_fd = np.array(
        [
            (team.residual(q + step * e) - team.residual(q - step * e)) / (2 * step)
            for e in np.eye(12)
        ]
    ).T
    step = 1e-4
    jdq_fd = (
        team.residual(q + step * qdot) - 2 * team.residual(q) + team.residual(q - step * qdot)
    ) / step**2
    print(
        f"\noffset {offset}: |J - J_fd| {np.abs(J - J_fd).max():.2g}, |Jdot qdot - fd| "
        f"{np.abs(jdq - jdq_fd).max():.2g} of {np.abs(jdq).max():.3g}"
    )
    assert np.abs(J - J_fd).max() < 1e-8  # measured 1.7e-10
    assert np.abs(jdq - jdq_fd).max() < 1e-5  # measured 2e-7 (second differences, step 1e-4)


def test_omega_and_the_reduced_model(team, rng):
    """D = dOmega/dq2 and Tdot xdot = d^2/dt^2 Omega(q2 + t q2dot) by finite differences of
    Newton's Omega; M~ against the calculator's kinetic energy; the reduced model's q2'' and
    lambda (eq. 3 on the manifold) against the full plant's KKT solve."""
    q2 = MOVED_Q2
    q = team.closed_chain_pose(q2)
    q2dot, tau = rng.standard_normal(6), 3 * rng.standard_normal(12)
    dep, ind = np.array(team.dependent), np.array(team.independent)
    Mr, hr, D, J1 = team.manifold_model(q, q2dot, team.true_parameters)

    def omega(x):
        return team.solve_closure(x, q)[dep]

    step = 1e-6
    D_fd = np.array(
        [(omega(q2 + step * e) - omega(q2 - step * e)) / (2 * step) for e in np.eye(6)]
    ).T
    assert np.abs(D - D_fd).max() < 1e-8  # measured 2.2e-10
    qdot, _, _ = closed_chain.manifold_velocity(team.residual_and_jacobian(q)[1], q2dot, dep, ind)
    _, _, _, _, jdq = team.terms(q, qdot, team.true_parameters)

    def second_difference(step):
        return (omega(q2 + step * q2dot) - 2 * omega(q2) + omega(q2 - step * q2dot)) / step**2

    curvature = (4 * second_difference(2e-4) - second_difference(4e-4)) / 3  # Richardson
    predicted = -np.linalg.solve(J1, jdq)
    assert np.abs(predicted - curvature).max() < 1e-7 * np.abs(predicted).max()  # 4e-9
    kinetic, _ = team.energy(q, qdot)
    assert abs(0.5 * q2dot @ Mr[6:, 6:] @ q2dot - kinetic) < 1e-12 * max(kinetic, 1.0)
    # eq. (3): M~ (0, q2'') + h~ = T^T tau - [J1^T lambda; 0] against the KKT solve (a = 0)
    solution = team.plant_solution(q, qdot, tau, np.zeros((12, 6)), team.true_parameters, 0.0)
    q2ddot, lam = solution[ind], solution[12:]
    T_tau = np.concatenate([tau[dep], tau[ind] + D.T @ tau[dep]])
    predicted = np.linalg.solve(Mr[6:, 6:], T_tau[6:] - hr[6:])
    assert np.allclose(predicted, q2ddot, rtol=1e-9, atol=1e-9)
    assert np.allclose(J1.T @ lam, T_tau[:6] - Mr[:6, 6:] @ q2ddot - hr[:6], rtol=1e-9, atol=1e-9)


def test_controller_model_on_the_true_model_gives_the_desired_motion_and_force(team, rng):
    """Eqs. (14)-(15) at one state: tau_ff and G of controller_model (eq. 6, v = 0) on the true
    model, applied to the plant (plant_outputs: tau - G lambda, no drift term), give
    q2'' = q2''^d + Kv (q2'^d - q2') + Kp (q2^d - q2) and lambda = lambda^d."""
    q = team.closed_chain_pose(MOVED_Q2)
    dep, ind = np.array(team.dependent), np.array(team.independent)
    q2dot = rng.standard_normal(6)
    qdot, _, _ = closed_chain.manifold_velocity(team.residual_and_jacobian(q)[1], q2dot, dep, ind)
    x = np.concatenate([q, qdot])
    q2_d, q2dot_d, q2ddot_d = (
        MOVED_Q2 + 0.01 * rng.standard_normal(6),
        rng.standard_normal(6),
        rng.standard_normal(6),
    )
    lambda_d = np.array([10.0, -2.0, -9.81, 0.3, -0.2, 0.1])
    r = np.concatenate([q2_d, q2dot_d, q2ddot_d, lambda_d])
    gains = (np.full(6, 50.0), np.full(6, 15.0), np.full(6, 10.0))
    q_model, tau, G, _, _ = team.controller_model(
        x, r, np.zeros(12), q, team.true_parameters, gains
    )
    assert np.abs(q_model - q).max() < 1e-12
    out = team.plant_outputs(x, tau, G, team.true_parameters, 0.0)
    layout = team.solution_layout
    qddot, lam = out[layout.qddot], out[layout.lambda_]
    wanted = q2ddot_d + 15.0 * (q2dot_d - q2dot) + 50.0 * (q2_d - MOVED_Q2)
    assert np.allclose(qddot[ind], wanted, rtol=0, atol=1e-8)
    assert np.allclose(lam, lambda_d, rtol=0, atol=1e-8)
    assert np.allclose(out[layout.tau_applied], tau - G @ lam, rtol=0, atol=1e-12)
    assert np.array_equal(out[layout.derivatives], np.concatenate([qdot, qddot]))
    nominal = team.plant_outputs(
        x,
        *team.controller_model(x, r, np.zeros(12), q, team.nominal_parameters, gains)[1:3],
        team.true_parameters,
        0.0,
    )
    assert np.abs(nominal[layout.lambda_] - lambda_d).max() > 0.1  # the model error


class Power(LeafSystem):
    """Integrates tau . qdot: the work of the applied torques."""

    def __init__(self, n: int):
        super().__init__()
        self._n = n
        self._state = self.DeclareVectorInputPort("state", 2 * n)
        self._tau = self.DeclareVectorInputPort("tau", n)
        self.DeclareContinuousState(1)

    def DoCalcTimeDerivatives(self, context, derivatives):
        derivatives.get_mutable_vector().SetAtIndex(
            0, self._state.Eval(context)[self._n :] @ self._tau.Eval(context)
        )


def simulate_plant(team, q0, tau, duration, qdot0=None, accuracy=1e-8, sample=None):
    """The CooperativePlant alone under constant torques from (q0, qdot0): (q, qdot, work of
    the torques, [(t, phi)] at the times in `sample` and at the end)."""
    n = team.sizes.joints
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", CooperativePlant(team))
    source = builder.AddSystem(ConstantVectorSource(tau))
    power = builder.AddSystem(Power(n))
    builder.Connect(source.get_output_port(), plant.GetInputPort("tau"))
    builder.Connect(plant.GetOutputPort("state"), power.get_input_port(0))
    builder.Connect(plant.GetOutputPort("tau_applied"), power.get_input_port(1))
    diagram = builder.Build()
    simulator = make_simulator(
        diagram,
        SimulatorConfig(
            integration_scheme="runge_kutta3",
            accuracy=accuracy,
            max_step_size=0.005,
            use_error_control=True,
        ),
    )
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPose(plant_context, q0, qdot0)
    simulator.Initialize()
    samples = []
    for t in sorted(set(sample or []) | {duration}):
        simulator.AdvanceTo(t)
        x = plant_context.get_continuous_state_vector().CopyToVector()
        samples.append((t, team.residual(x[:n])))
    x = plant_context.get_continuous_state_vector().CopyToVector()
    work = power.GetMyContextFromRoot(context).get_continuous_state_vector().GetAtIndex(0)
    return x[:n], x[n:], work, samples


def constant_torques(team, q0):
    """Torques that hold the chain at q0 against gravity (h at rest), plus a small push on the
    shoulders and elbows: the chain leaves the unstable rest and moves by up to ~90 deg in 1 s
    (the wrists most), within the joints' limits."""
    hold = team.terms(q0, np.zeros(12), team.true_parameters)[1]
    push = np.array([10.0, -12.0, 8.0, 0.0, 0.0, 0.0, -6.0, 10.0, -6.0, 0.0, 0.0, 0.0]) * 1e-3
    return hold + push


@pytest.fixture(scope="module")
def one_second(team):
    q0 = team.closed_chain_pose(START_Q2)
    tau = constant_torques(team, q0)
    q, qdot, work, _ = simulate_plant(team, q0, tau, 1.0)
    return q0, tau, q, qdot, work


def test_plant_against_a_sap_weld_simulation(team, one_second):
    """q(1 s) of the plant alone against Drake's discrete MultibodyPlant (SAP) whose weld
    constraint holds the right arm's grasp frame on the box, from the same closed pose at
    rest under the same constant torques: they agree to first order in the SAP step."""
    q0, tau, q, _, _ = one_second
    assert np.degrees(np.abs(q - q0).max()) > 30.0  # measured 89 deg (right.3)
    differences = {}
    for step in (1e-3, 1e-4):
        model = build_model(team.description, time_step=step, weld_grasps=True)
        plant = model.plant
        context = plant.CreateDefaultContext()
        order = np.argsort(model.q_index)
        plant.SetPositions(context, q0[order])
        plant.get_applied_generalized_force_input_port().FixValue(context, tau[order])
        Simulator(plant, context).AdvanceTo(1.0)
        q_sap = plant.GetPositions(context)[model.q_index]
        differences[step] = np.degrees(np.abs(q_sap - q).max())
    print(
        f"\nq(1 s): SAP weld at 1 ms {differences[1e-3]:.3g} deg, at 0.1 ms "
        f"{differences[1e-4]:.3g} deg from the plant"
    )
    assert differences[1e-4] < 0.03  # measured 0.014 deg
    assert differences[1e-4] < 0.2 * differences[1e-3]  # measured 0.14 deg at 1 ms


def test_work_of_the_torques_equals_the_change_of_energy(team, one_second):
    """Under gravity: the work of the applied torques over 1 s equals the change of kinetic
    plus potential energy (the grasp's forces do no work on the closed chain)."""
    q0, _, q, qdot, work = one_second
    kinetic0, potential0 = team.energy(q0, np.zeros(12))
    kinetic, potential = team.energy(q, qdot)
    change = kinetic + potential - kinetic0 - potential0
    print(
        f"\n1 s: work {work:.9g} J, kinetic {kinetic:.6g} J, potential change "
        f"{potential - potential0:.6g} J, work - energy change {work - change:.2g} J"
    )
    assert kinetic > 1.0  # measured 6.0 J
    assert abs(work - change) < 1e-6 * kinetic  # measured 1.2e-10 J of 7.2 J of work


def test_baumgarte_pulls_an_orientation_error_back(team):
    """The right arm's wrist turned by 0.02 rad (the grasp's orientation error ~0.02 and a
    position error of a few mm) at rest under the holding torques: the stabilisation makes
    phi'' + 2 a phi' + a^2 phi = 0, so phi(t) = phi(0) (1 + a t) exp(-a t) (a = 20 1/s)."""
    q0 = team.closed_chain_pose(START_Q2)
    q = q0.copy()
    q[[9, 10, 11]] += [0.02, -0.015, 0.02]
    phi0 = team.residual(q)
    assert np.abs(phi0[3:]).max() > 0.01
    tau = team.terms(q, np.zeros(12), team.true_parameters)[1]
    *_, samples = simulate_plant(team, q, tau, 0.5, accuracy=1e-10, sample=[0.05, 0.1, 0.2])
    a = 20.0
    for t, phi in samples:
        expected = phi0 * (1 + a * t) * math.exp(-a * t)
        print(
            f"t {t}: |e| {np.abs(phi[3:]).max():.3g} (expected "
            f"{np.abs(expected[3:]).max():.3g}), |p| {np.abs(phi[:3]).max():.3g}"
        )
        assert np.abs(phi - expected).max() < 1e-3 * np.abs(phi0).max()
    assert np.abs(samples[-1][1][3:]).max() < 1e-3 * np.abs(phi0[3:]).max()  # 11 exp(-10)


def test_nominal_model_and_payload(team):
    """The nominal model scales each link's mass and central inertia by the description's
    factors (the centres of mass stay); a payload adds a point mass at the box's origin."""
    true = team.true_parameters.reshape(-1, INERTIAL_SIZE)
    nominal = team.nominal_parameters.reshape(-1, INERTIAL_SIZE)
    d = team.description
    factors = [(f.mass_factor, f.inertia_factor) for a in d.arms for f in a.nominal.links]
    factors.append((d.object.nominal.mass_factor, d.object.nominal.inertia_factor))
    assert len(factors) == len(true) == 13
    for t, n, (mass, inertia) in zip(true, nominal, factors):
        assert np.isclose(n[0], mass * t[0]) and np.allclose(n[1:4], t[1:4])
        assert np.allclose(n[4:], inertia * t[4:])
    assert np.isclose(true[-1, 0], 2.0)  # the box
    heavier = team.parameters(payload=0.5).reshape(-1, INERTIAL_SIZE)
    assert np.isclose(heavier[-1, 0], 2.5) and np.allclose(heavier[:-1], true[:-1])
    q = team.closed_chain_pose(START_Q2)
    M, M_heavy = (
        team.terms(q, np.zeros(12), p)[0] for p in (team.true_parameters, heavier.ravel())
    )
    assert np.abs(M_heavy - M).max() > 1e-3  # the calculator uses the parameters it is given


# ---------------------------------------------------------------- bad descriptions


def changed_description(tmp_path, change) -> str:
    """The shipped spatial-pair changed by change(data), in a temporary file (model paths made
    absolute)."""
    data = yaml.safe_load((TEAM_DIR / "spatial-pair.yaml").read_text())
    for arm in data["arms"]:
        arm["model"] = str((TEAM_DIR / arm["model"]).resolve())
    change(data)
    path = tmp_path / "spatial-changed.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def prismatic_model(tmp_path) -> str:
    text = (TEAM_DIR / "../models/arm6.urdf").resolve().read_text()
    path = tmp_path / "slider.urdf"
    path.write_text(text.replace('name="joint3" type="revolute"', 'name="joint3" type="prismatic"'))
    return str(path)


def malformed_model(tmp_path) -> str:
    path = tmp_path / "broken.urdf"
    path.write_text('<robot name="broken"><link name="a"/>')
    return str(path)


BAD_DESCRIPTIONS = [
    (
        lambda d, p: d["arms"][0].update(model=malformed_model(p)),
        "arms[0].model: Drake's Parser could not read",
    ),
    (lambda d, p: d["arms"][0].update(model="arm6.stl"), "arms[0].model: must be a .urdf or"),
    (lambda d, p: d["arms"][1].update(model="missing.urdf"), "arms[1].model: no such file"),
    (
        lambda d, p: d["arms"][1].update(model=prismatic_model(p)),
        "arms[1]: joint 'joint3' on the arm's chain is prismatic",
    ),
    (
        lambda d, p: d["arms"][0].update(start_deg=[0.0, 10.0]),
        "arms[0].start_deg: must have 6 values",
    ),
    (
        lambda d, p: d["arms"][0]["base"].update(rpy_deg=[0.0, 0.0]),
        "arms[0].base.rpy_deg: must have 3 values",
    ),
    (
        lambda d, p: d["arms"][1]["grasp"].update(xyz=[0.0, "near", 0.05]),
        "arms[1].grasp.xyz[1]: must be a number",
    ),
    (
        lambda d, p: d["arms"][0]["nominal"]["links"][2].update(mass_factor=0.0),
        "arms[0].nominal.links[2].mass_factor: must be in (0, 100]",
    ),
    (
        lambda d, p: d["arms"][1]["nominal"].update(links=[{"mass_factor": 1.0}]),
        "arms[1].nominal.links: must have 6 entries",
    ),
    (lambda d, p: d["object"].update(mass=-2.0), "object.mass: must be"),
    (lambda d, p: d["object"].update(size=[0.3, 0.16]), "object.size: must have 3 values"),
    (lambda d, p: d["object"]["grasps"][1].update(arm="left"), "object.grasps[1].arm: must name"),
    (
        lambda d, p: d.update(gravity=[0.0, 0.0, float("nan")]),
        "gravity[2]: must be a finite number",
    ),
    (lambda d, p: d.update(independent=["left.0", "left.1"]), "independent: the 6 grasp"),
    (
        lambda d, p: d.update(independent=[f"left.{j}" for j in range(5)] + ["nose.2"]),
        "independent[5]: unknown joint 'nose.2'",
    ),
    (lambda d, p: d["arms"][1].update(name="left"), "arms[1].name: must be a unique name"),
    (lambda d, p: d["arms"][0].update(colour="red"), "arms[0].colour: unknown field"),
]


@pytest.mark.parametrize(
    "change, message", BAD_DESCRIPTIONS, ids=[m.split(":")[0] for _, m in BAD_DESCRIPTIONS]
)
def test_bad_spatial_description_is_one_clear_line(tmp_path, change, message):
    path = changed_description(tmp_path, lambda d: change(d, tmp_path))
    with pytest.raises(ConfigError) as error:
        load_config("spatial-pair", [f"system={path}"])
    text = str(error.value)
    assert message in text and "\n" not in text, text


def test_model_paths_are_relative_to_the_description(tmp_path):
    """A copy of the description elsewhere with a relative model path finds the model there."""
    data = yaml.safe_load((TEAM_DIR / "spatial-pair.yaml").read_text())
    (tmp_path / "models").mkdir()
    model = (TEAM_DIR / data["arms"][0]["model"]).resolve()
    (tmp_path / "models" / "arm.urdf").write_text(model.read_text())
    for arm in data["arms"]:
        arm["model"] = "models/arm.urdf"
    (tmp_path / "pair.yaml").write_text(yaml.safe_dump(data))
    team = load_team(str(tmp_path / "pair.yaml"))
    assert team.sizes.joints == 12 and team.sizes.constraints == 6
    assert np.allclose(team.true_parameters, load_team("spatial-pair").true_parameters)


@pytest.mark.parametrize(
    "override, field",
    [
        ("gains.kp=[50, 50]", "gains.kp: must have 6 values"),
        ("gains.kf=[10, 10, 10]", "gains.kf: must have 6 values"),
        ("network.output_scale=[15, 15, 15, 3, 3]", "network.output_scale: must have 12 values"),
        ("trajectory.q2_final_deg=[10, 20, 88, 8, -12]", "trajectory.q2_final_deg: must have 6"),
        ("trajectory.q2_final_deg=[0, 60, 0, 0, -20, 0]", "trajectory.q2_final_deg: the path"),
    ],
)
def test_config_sizes_follow_the_spatial_system(override, field):
    """The fields' sizes at loading; the path at resolving (mm_drake.config.resolve)."""
    with pytest.raises(ConfigError) as error:
        resolve(load_config("spatial-pair", [override]))
    assert str(error.value).startswith(field), str(error.value)


def test_a_path_beyond_a_joint_limit_is_refused(tmp_path):
    """The right arm's wrist roll limited to +-0.5 rad: the task's path needs -45 deg there."""
    text = (TEAM_DIR / "../models/arm6.urdf").resolve().read_text()
    limited = text.replace(
        '<limit lower="-2.9671" upper="2.9671" effort="30"',
        '<limit lower="-0.5" upper="0.5" effort="30"',
    )
    assert limited.count('lower="-0.5"') == 1
    (tmp_path / "limited.urdf").write_text(limited)
    path = changed_description(
        tmp_path, lambda d: d["arms"][1].update(model=str(tmp_path / "limited.urdf"))
    )
    with pytest.raises(
        ConfigError,
        match=r"trajectory.q2_final_deg: .* needs joint right.3 at "
        r"-2\d.\d\d deg, outside its limits \[-28.6, 28.6\]",
    ):
        resolve(load_config("spatial-pair", [f"system={path}"]))


def test_the_cli_refuses_a_bad_spatial_description_in_one_line(tmp_path, capsys):
    from mm_drake.cli import main

    path = changed_description(tmp_path, lambda d: d["object"].update(mass=-2.0))
    code = main(
        [
            "run",
            "--config",
            "spatial-pair",
            "--set",
            f"system={path}",
            "--trials",
            "1",
            "--out",
            str(tmp_path / "out"),
        ]
    )
    err = capsys.readouterr().err.strip()
    assert code == 2 and "object.mass" in err and "\n" not in err, err
    assert not pathlib.Path(tmp_path / "out" / "trials.csv").exists()


# ---------------------------------------------------------------- learning


def test_exact_model_spatial_pair_has_zero_position_and_force_error():
    """Eqs. (14)-(15) in 3D: with the true model in the controller and the true acceleration
    the errors vanish (v = 0); the nominal model's factors leave an error to learn."""
    exact = run_experiment(
        load_config(
            "spatial-pair",
            ["controller_model=exact", "network.enabled=false", "estimator.kind=exact", "trials=1"],
        )
    )[0]
    print(
        f"\nexact: peak errors {exact['peak_position_error_deg']:.2g} deg, "
        f"{exact['peak_force_error']:.2g} N"
    )
    assert exact["peak_position_error_deg"] < 1e-4  # measured 3.7e-6 deg
    assert exact["peak_force_error"] < 1e-4  # measured 6.6e-6 N
    nominal = run_experiment(load_config("spatial-pair", ["network.enabled=false", "trials=1"]))[0]
    assert nominal["peak_position_error_deg"] > 0.5  # measured 1.43 deg


@pytest.mark.slow
def test_spatial_pair_learns_in_30_trials():
    """The issue's target: mu_30 <= 0.7 mu_1, the position and force errors fall, the residual
    stays below 1e-5 in every trial (~50 s)."""
    rows = run_experiment(load_config("spatial-pair", ["trials=30"]))
    first, last = rows[0], rows[-1]
    print(
        f"\nspatial-pair: mu {first['mu']:.4g} -> {last['mu']:.4g}, position "
        f"{first['position_error']:.4g} -> {last['position_error']:.4g}, force "
        f"{first['force_error']:.4g} -> {last['force_error']:.4g}, peak residual "
        f"{max(r['peak_residual'] for r in rows):.2g}"
    )
    assert last["mu"] <= 0.7 * first["mu"]
    assert last["position_error"] < first["position_error"]
    assert last["force_error"] < first["force_error"]
    assert max(r["peak_residual"] for r in rows) < 1e-5


# ---------------------------------------------------------------- drawing


def test_the_drawing_plant_puts_the_box_where_the_calculator_does(team, rng):
    """The drawing plant (the same models with their visual geometry, through
    MultibodyPositionToGeometryPose and SceneGraph) draws the box at the calculator's object
    pose, for a closed pose and an arbitrary q."""
    from pydrake.geometry import Meshcat, MeshcatParams

    from mm_drake.viewer.meshcat_scene import Scene

    scene = Scene(team, Meshcat(MeshcatParams(host="localhost", port=0)))
    assert scene.diagram.get_name() == "spatial_scene"
    for q in (team.closed_chain_pose(MOVED_Q2), rng.uniform(-2, 2, 12)):
        scene.publish(0.0, q)
        sg = scene.diagram.GetSubsystemByName("scene_graph")
        query = sg.get_query_output_port().Eval(sg.GetMyContextFromRoot(scene.context))
        inspector = query.inspector()
        poses = [
            (inspector.GetName(g), query.GetPoseInWorld(g)) for g in inspector.GetAllGeometryIds()
        ]
        box = [pose for name, pose in poses if name.endswith("box")]
        assert len(box) == 1
        np.testing.assert_allclose(box[0].translation(), team.object_point(q), atol=1e-12)
        assert len(poses) == 2 * 10 + 1  # the model's 10 visuals per arm, the box


def test_recordings_of_a_spatial_run(team, tmp_path):
    """figures/trial_NNNN.html from logs/trial_NNNN.npz: the arms, the box, the force arrows,
    the desired path and the animation are in the page's Meshcat commands."""
    import base64
    import re

    from mm_drake.viewer.meshcat_scene import write_recordings

    q0, q1 = team.closed_chain_pose(START_Q2), team.closed_chain_pose(MOVED_Q2)
    times = np.linspace(0.0, 0.2, 41)
    state = np.vstack(
        [np.outer(q0, 1 - times / 0.2) + np.outer(q1, times / 0.2), np.zeros((12, 41))]
    )
    force = np.outer([10.0, 0.0, -9.81, 0.0, 0.0, 0.0], times / 0.2)
    (tmp_path / "logs").mkdir()
    np.savez_compressed(
        tmp_path / "logs" / "trial_0003.npz",
        times=times,
        state=state,
        **{"lambda": force, "lambda_desired": force},
    )
    path_points = np.array([team.object_point(q) for q in state[:12].T]).T
    (page,) = write_recordings(tmp_path, team, desired_path=lambda t: path_points)
    assert page == tmp_path / "figures" / "trial_0003.html"
    html = page.read_text()
    commands = b"".join(
        base64.b64decode(data)
        for data in re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    )
    for name in (
        b"/drake/arms/left/arm6/link6",
        b"/drake/arms/right/arm6/link6",
        b"/drake/arms/box",
        b"/drake/mm_drake/force",
        b"/drake/mm_drake/desired_force",
        b"/drake/mm_drake/desired_path",
        b"set_animation",
    ):
        assert name in commands, name


def test_a_bad_spatial_log_is_one_clear_error_before_any_meshcat(team, tmp_path, monkeypatch):
    """A log whose state is too short: ResultsError naming the file and the field, raised before
    a Meshcat exists (a Meshcat kept alive by the error's traceback and freed later by the
    garbage collector on another thread, e.g. a Dask worker's, aborts the process)."""
    from mm_drake.experiment.results import ResultsError
    from mm_drake.viewer import meshcat_scene

    def no_meshcat(*args, **kwargs):
        raise AssertionError("a Meshcat was made for a log that cannot be drawn")

    monkeypatch.setattr(meshcat_scene, "Meshcat", no_meshcat)
    (tmp_path / "logs").mkdir()
    np.savez_compressed(
        tmp_path / "logs" / "trial_0003.npz", times=np.zeros(3), state=np.zeros((5, 3))
    )
    with pytest.raises(ResultsError, match=r"trial_0003.npz: log.state: must be"):
        meshcat_scene.write_recordings(tmp_path, team)
