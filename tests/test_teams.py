"""Planar teams from a description: the generic kinematics and dynamics against Drake's
MultibodyPlant (with gravity and a held object), the paper's pair as a description against
Appendix G's closed form, and the three-arm team's plant alone (constraint kept, energy
balanced)."""

import numpy as np
import pytest
import yaml
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    JacobianWrtVariable,
    RevoluteJoint,
    RotationalInertia,
    SpatialInertia,
)
from pydrake.systems.analysis import SimulatorConfig
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from mm_drake.config.resolve import resolve
from mm_drake.config.schema import ConfigError, load_config
from mm_drake.diagram.closed_loop import make_simulator
from mm_drake.paper import kinematics, table_i
from mm_drake.paper.dynamics import bias_term, mass_matrix
from mm_drake.studies.run import run_experiment
from mm_drake.systems.cooperative import CooperativePlant
from mm_drake.teams.description import TEAM_DIR, load_description
from mm_drake.teams.planar import PlanarTeam, load_team


def changed_description(tmp_path, change, name="three-arms") -> str:
    """The path of a shipped description changed by change(data), in a temporary file."""
    data = yaml.safe_load((TEAM_DIR / f"{name}.yaml").read_text())
    change(data)
    path = tmp_path / f"{name}-changed.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def off_axis(data) -> None:
    """Gravity in the plane, centres of mass off the links' axes, the bar's off its middle."""
    data["gravity"] = [1.3, -9.81]
    for index, arm in enumerate(data["arms"]):
        for j, link in enumerate(arm["links"]):
            link["com"] = [link["com"][0], 0.02 * (index + 1) - 0.015 * j]
    data["object"]["com"] = [0.12, -0.03]


class TeamOracle:
    """The team's arms in a MultibodyPlant (revolute joints about z in the x-y plane, gravity
    in the plane), the object a body welded to the carrier's last link."""

    def __init__(self, team: PlanarTeam):
        d = team.description
        plant = MultibodyPlant(0.0)
        self.tips, self.points = [], []
        for a in d.arms:
            parent = plant.world_frame()
            X = RigidTransform(
                RotationMatrix.MakeZRotation(np.radians(a.base_angle_deg)), [*a.base, 0.0]
            )
            for j, link in enumerate(a.links):
                body = plant.AddRigidBody(
                    f"{a.name}{j}",
                    SpatialInertia.MakeFromCentralInertia(
                        link.mass, [*link.com, 0.0], RotationalInertia(1.0, 1.0, link.inertia)
                    ),
                )
                frame = plant.AddFrame(FixedOffsetFrame(f"{a.name}{j}_in", parent, X))
                plant.AddJoint(
                    RevoluteJoint(f"{a.name}{j}_joint", frame, body.body_frame(), [0, 0, 1])
                )
                parent, X = body.body_frame(), RigidTransform([link.length, 0.0, 0.0])
            self.tips.append((parent, link.length))
        o, k = d.object, team.kinematics
        carrier_frame, length = self.tips[k.carrier]
        g0 = o.grasps[0]
        X_tip_object = RigidTransform(
            RotationMatrix.MakeZRotation(np.radians(g0.angle_deg)), [*g0.position, 0.0]
        ).inverse()
        X_link_object = RigidTransform([length, 0.0, 0.0]) @ X_tip_object
        if o.mass > 0:
            body = plant.AddRigidBody(
                "object",
                SpatialInertia.MakeFromCentralInertia(
                    o.mass, [*o.com, 0.0], RotationalInertia(1.0, 1.0, o.inertia)
                ),
            )
            plant.WeldFrames(carrier_frame, body.body_frame(), X_link_object)
        # where each holder's tip must be, on the carrier's last link
        self.targets = []
        for g in o.grasps[1:]:
            X_object_grasp = RigidTransform(
                RotationMatrix.MakeZRotation(np.radians(g.angle_deg)), [*g.position, 0.0]
            )
            self.targets.append((X_link_object @ X_object_grasp).translation())
        plant.mutable_gravity_field().set_gravity_vector([*d.gravity, 0.0])
        plant.Finalize()
        self.plant, self.context, self.team = plant, plant.CreateDefaultContext(), team

    def terms(self, q, qdot):
        plant, context = self.plant, self.context
        plant.SetPositions(context, q)
        plant.SetVelocities(context, qdot)
        M = plant.CalcMassMatrix(context)
        h = plant.CalcBiasTerm(context) - plant.CalcGravityGeneralizedForces(context)
        k, world = self.team.kinematics, plant.world_frame()
        carrier_frame, _ = self.tips[k.carrier]
        rows, bias = [], []
        for i, holder in enumerate(k.holders):
            holder_frame, length = self.tips[holder]
            points = ((carrier_frame, self.targets[i], 1.0), (holder_frame, [length, 0, 0], -1.0))
            Jv = sum(
                sign
                * plant.CalcJacobianTranslationalVelocity(
                    context, JacobianWrtVariable.kV, frame, point, world, world
                )[:2]
                for frame, point, sign in points
            )
            Jw = sum(
                sign
                * plant.CalcJacobianAngularVelocity(
                    context, JacobianWrtVariable.kV, frame, world, world
                )[2]
                for frame, point, sign in points
            )
            a = sum(
                sign
                * plant.CalcBiasTranslationalAcceleration(
                    context, JacobianWrtVariable.kV, frame, np.reshape(point, (3, 1)), world, world
                )[:2, 0]
                for frame, point, sign in points
            )
            rows += [Jv, Jw[None, :]]
            bias += [a, [0.0]]
        return M, h, np.vstack(rows), np.concatenate(bias)


@pytest.fixture
def gravity_team(tmp_path):
    return PlanarTeam(load_description(changed_description(tmp_path, off_axis)))


def test_planar_team_against_multibody_plant(gravity_team, rng):
    """M, h (Coriolis and gravity), J and Jdot qdot of the three-arm team, gravity in the plane,
    centres of mass off the links' axes (the B coefficients) and the 1 kg bar welded to the left
    arm, against MultibodyPlant at random states."""
    team = gravity_team
    n = team.sizes.joints
    assert np.abs(team.true_parameters[n * n : 2 * n * n]).max() > 1e-3, "B must be exercised"
    oracle = TeamOracle(team)
    worst = np.zeros(4)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, team.sizes.joints)
        qdot = rng.normal(scale=2.0, size=team.sizes.joints)
        M, h, _, J, jdq = team.terms(q, qdot, team.true_parameters)
        M_o, h_o, J_o, jdq_o = oracle.terms(q, qdot)
        worst = np.maximum(
            worst,
            [
                np.abs(M - M_o).max(),
                np.abs(h - h_o).max(),
                np.abs(J - J_o).max(),
                np.abs(jdq - jdq_o).max(),
            ],
        )
    print(
        f"\nplanar team vs MultibodyPlant: M {worst[0]:.2g}, h {worst[1]:.2g}, "
        f"J {worst[2]:.2g}, Jdot qdot {worst[3]:.2g}"
    )
    # measured 2.7e-15, 1.4e-14, 8.9e-16, 2.1e-14
    assert worst[0] < 3e-14 and worst[1] < 2e-13 and worst[2] < 1e-14 and worst[3] < 2e-13


PAPER_GENERIC = load_team("paper-generic")


@pytest.mark.parametrize("which", ["true", "nominal"])
def test_paper_pair_as_a_description_equals_the_closed_form(rng, which):
    """system: paper-generic's M, h, phi, J and Jdot qdot (Table I's true set from physical
    links, its estimated set as link-pair coefficients) equal Appendix G's closed form."""
    team = PAPER_GENERIC
    params, closed = (
        (team.true_parameters, table_i.TABLE_I_TRUE)
        if which == "true"
        else (team.nominal_parameters, table_i.TABLE_I_ESTIMATED)
    )
    worst = 0.0
    for _ in range(50):
        q, qdot = rng.uniform(-np.pi, np.pi, 5), rng.normal(scale=2.0, size=5)
        M, h, phi, J, jdq = team.terms(q, qdot, params)
        worst = max(
            worst,
            np.abs(M - mass_matrix(q, closed)).max(),
            np.abs(h - bias_term(q, qdot, closed)).max(),
            np.abs(phi - kinematics.constraint(q)).max(),
            np.abs(J - kinematics.constraint_jacobian(q)).max(),
            np.abs(jdq - kinematics.constraint_bias(q, qdot)).max(),
        )
    assert worst < 1e-12, worst


def test_newton_omega_equals_the_analytic_inverse_kinematics(rng):
    """Omega by Newton from the description's start pose against the analytic inverse
    kinematics, at random reachable q2 around the paper's path; an unreachable q2 is a
    PoseError for both."""
    tried = 0
    while tried < 20:
        q2 = np.radians([rng.uniform(60, 100), rng.uniform(20, 70)])
        try:
            analytic = kinematics.closed_chain_pose(q2)
        except kinematics.PoseError:
            with pytest.raises(kinematics.PoseError, match="Newton"):
                PAPER_GENERIC.closed_chain_pose(q2)
            continue
        np.testing.assert_allclose(
            PAPER_GENERIC.closed_chain_pose(q2), analytic, rtol=0, atol=1e-12
        )
        tried += 1


def test_newton_is_written_once_compiled_and_in_python(rng):
    """team_base.newton_method's one text, compiled inside a planar team (what the controller
    runs) and run as plain Python with the same kernels, gives the same pose to the bit."""
    from mm_drake.chain import closed_chain, planar_chain
    from mm_drake.teams.base import NEWTON_ITERATIONS, NEWTON_TOLERANCE, newton_method

    def closure(q, kin):
        phi, J, _ = planar_chain.closure_terms(q, q, kin)
        return phi, J

    def step(J, phi, dependent):
        return closed_chain.solve(J[:, dependent], phi)

    python_newton = newton_method(closure, step)
    team = load_team("three-arms")
    dep, ind = np.array(team.dependent), np.array(team.independent)
    for _ in range(5):
        q2 = team.start[ind] + rng.uniform(-0.01, 0.01, len(ind))
        args = (q2, team.start, dep, ind, team.kinematics, NEWTON_TOLERANCE, NEWTON_ITERATIONS)
        q, used = python_newton(*args)
        assert used > 0
        np.testing.assert_array_equal(q, team.solve_closure(q2, team.start))


def test_every_team_is_a_team_and_the_paper_owns_its_table_i():
    """The three kinds of team implement the one abstract seam (a Team lacking a method cannot
    be made); the paper's pair's parameters come from its tables, with a payload at the tip."""
    from mm_drake.paper.dynamics import parameter_constants
    from mm_drake.teams.base import Team
    from mm_drake.teams.planar import PAPER_TEAM, PaperTeam

    for name, dimension in (("paper", 2), ("three-arms", 2), ("spatial-pair", 3)):
        team = load_team(name)
        assert isinstance(team, Team) and team.dimension == dimension
        assert len(team.grasp_point(team.start)) == dimension
    with pytest.raises(TypeError, match="abstract"):
        type("Half", (Team,), {"residual": lambda self, q: q})()
    true, nominal = table_i.TABLE_I_TRUE, table_i.TABLE_I_ESTIMATED
    assert PAPER_TEAM.with_tables(true, nominal) is PAPER_TEAM
    np.testing.assert_array_equal(PAPER_TEAM.true_parameters, parameter_constants(true))
    np.testing.assert_array_equal(PAPER_TEAM.nominal_parameters, parameter_constants(nominal))
    swapped = PAPER_TEAM.with_tables(nominal, true)
    assert isinstance(swapped, PaperTeam)
    np.testing.assert_array_equal(swapped.nominal_parameters, parameter_constants(true))
    np.testing.assert_array_equal(
        swapped.parameters(0.5), parameter_constants(table_i.with_payload(nominal, 0.5))
    )
    assert load_team("three-arms").with_tables(nominal, true) is load_team("three-arms")


def test_paper_generic_gives_the_closed_forms_mu():
    """The whole closed loop through the generic path: mu of 3 trials of `working` within 1e-9
    (relative) of the closed form's."""
    closed = run_experiment(load_config("working", ["trials=3"]))
    generic = run_experiment(load_config("working", ["trials=3", "system=paper-generic"]))
    for a, b in zip(closed, generic):
        for key in ("mu", "position_error", "force_error"):
            assert b[key] == pytest.approx(a[key], rel=1e-9, abs=0), key
    print(
        "\nmu, closed form vs paper-generic:",
        [f"{a['mu']:.15g} / {b['mu']:.15g}" for a, b in zip(closed, generic)],
    )


class Power(LeafSystem):
    """The work of the joint torques, integral of qdot . tau."""

    def __init__(self, n):
        super().__init__()
        self._n = n
        self._state = self.DeclareVectorInputPort("state", 2 * n)
        self._tau = self.DeclareVectorInputPort("tau", n)
        self.DeclareContinuousState(1)

    def DoCalcTimeDerivatives(self, context, derivatives):
        derivatives.get_mutable_vector().SetAtIndex(
            0, self._state.Eval(context)[self._n :] @ self._tau.Eval(context)
        )


def test_three_arm_plant_under_constant_torques_keeps_the_chain_and_the_energy():
    """The three-arm team alone (no gravity) under constant torques for 1 s: the constraint
    residual stays below 1e-6 and the kinetic energy equals the work of the torques."""
    team = load_team("three-arms")
    n = team.sizes.joints
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", CooperativePlant(team))
    torques = builder.AddSystem(ConstantVectorSource(np.linspace(-1.5, 2.0, n)))
    work = builder.AddSystem(Power(n))
    builder.Connect(torques.get_output_port(), plant.GetInputPort("tau"))
    builder.Connect(plant.GetOutputPort("state"), work.get_input_port(0))
    builder.Connect(plant.GetOutputPort("tau_applied"), work.get_input_port(1))
    diagram = builder.Build()
    simulator = make_simulator(
        diagram,
        SimulatorConfig(
            integration_scheme="runge_kutta3",
            accuracy=1e-10,
            max_step_size=0.005,
            use_error_control=True,
        ),
    )
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPose(plant_context, team.closed_chain_pose(np.radians([80.0, 30.0, -20.0])))
    worst = [0.0]

    def monitor(root):
        worst[0] = max(
            worst[0],
            np.abs(
                plant.GetOutputPort("constraint_residual").Eval(plant.GetMyContextFromRoot(root))
            ).max(),
        )
        from pydrake.systems.framework import EventStatus

        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    simulator.Initialize()
    simulator.AdvanceTo(1.0)
    x = plant_context.get_continuous_state_vector().CopyToVector()
    q, qdot = x[:n], x[n:]
    M = team.terms(q, qdot, team.true_parameters)[0]
    kinetic = 0.5 * qdot @ M @ qdot
    done = work.GetMyContextFromRoot(context).get_continuous_state_vector().GetAtIndex(0)
    print(
        f"\nthree arms, 1 s: residual {worst[0]:.2g}, kinetic energy {kinetic:.6g} J, "
        f"work {done:.6g} J, difference {abs(kinetic - done):.2g} J"
    )
    assert np.abs(qdot).max() > 0.3, "the torques must move the chain"
    assert worst[0] < 1e-11  # measured 5.4e-13 (the issue asks for < 1e-6)
    assert abs(kinetic - done) < 1e-11  # measured 6.4e-13 J of 0.25 J


@pytest.mark.slow
def test_three_arms_learns_in_30_trials():
    """The issue's target: mu_30 <= 0.7 mu_1, the position and force errors fall, the residual
    stays below 1e-5 in every trial."""
    rows = run_experiment(load_config("three-arms", ["trials=30"]))
    first, last = rows[0], rows[-1]
    print(
        f"\nthree-arms: mu {first['mu']:.4g} -> {last['mu']:.4g}, position "
        f"{first['position_error']:.4g} -> {last['position_error']:.4g}, force "
        f"{first['force_error']:.4g} -> {last['force_error']:.4g}, peak residual "
        f"{max(r['peak_residual'] for r in rows):.2g}"
    )
    assert last["mu"] <= 0.7 * first["mu"]
    assert last["position_error"] < first["position_error"]
    assert last["force_error"] < first["force_error"]
    assert max(r["peak_residual"] for r in rows) < 1e-5


def test_exact_model_team_has_zero_position_and_force_error():
    """Eqs. (14)-(15) for the three-arm team: with its true model in the controller and the
    true acceleration, the errors vanish (v = 0, no network)."""
    config = load_config(
        "three-arms",
        ["controller_model=exact", "network.enabled=false", "estimator.kind=exact", "trials=1"],
    )
    row = run_experiment(config)[0]
    assert row["peak_position_error_deg"] < 1e-5 and row["peak_force_error"] < 1e-5
    nominal = run_experiment(load_config("three-arms", ["network.enabled=false", "trials=1"]))[0]
    assert nominal["peak_position_error_deg"] > 0.3  # the model error the network must learn


BAD_DESCRIPTIONS = [
    (lambda d: d["arms"][0]["links"][1].update(mass=-1.0), "arms[0].links[1].mass: must be"),
    (lambda d: d["arms"][1].update(start_deg=[80.0]), "arms[1].start_deg: must have 3 values"),
    (lambda d: d.update(independent=["left.0", "left.1"]), "independent: the 6 closure"),
    (
        lambda d: d.update(independent=["left.0", "left.1", "nose.2"]),
        "independent[2]: unknown joint 'nose.2'",
    ),
    (lambda d: d["object"]["grasps"][1].update(arm="left"), "object.grasps[1].arm: must name"),
    (lambda d: d["arms"][2].update(name="left"), "arms[2].name: must be a unique name"),
    (
        lambda d: d["arms"][0]["links"][0].update(colour="red"),
        "arms[0].links[0].colour: unknown field",
    ),
    (
        lambda d: d["arms"][0]["links"][0].update(length="long"),
        "arms[0].links[0].length: must be a number",
    ),
    (
        lambda d: d["nominal"]["arms"][1].update(coefficients={"A": [[1.0]]}),
        "nominal.arms[1]: give either links",
    ),
    (lambda d: d.update(gravity=[0.0, float("nan")]), "gravity[1]: must be a finite number"),
    (
        lambda d: d["object"].update(grasps=d["object"]["grasps"][:2]),
        "object.grasps: one grasp per arm",
    ),
]


@pytest.mark.parametrize(
    "change, message", BAD_DESCRIPTIONS, ids=[m.split(":")[0] for _, m in BAD_DESCRIPTIONS]
)
def test_bad_description_is_one_clear_line(tmp_path, change, message):
    path = changed_description(tmp_path, change)
    with pytest.raises(ConfigError) as error:
        load_config("three-arms", [f"system={path}"])
    text = str(error.value)
    assert message in text and "\n" not in text, text


def test_a_singular_dependent_block_is_refused(tmp_path):
    """Independent joints whose complement barely closes the chain: with left.0, middle.2 and
    right.0 independent, the dependent block J1's smallest singular value is 0.004 at the start
    (of the 84 choices, the only one below team.SINGULAR_VALUE = 0.01 there)."""
    path = changed_description(
        tmp_path, lambda d: d.update(independent=["left.0", "middle.2", "right.0"])
    )
    with pytest.raises(ConfigError, match="trajectory.q2_initial_deg: .*singular value"):
        resolve(
            load_config(
                "three-arms",
                [
                    f"system={path}",
                    "trajectory.q2_initial_deg=[80, -20, 100]",
                    "trajectory.q2_final_deg=[75, -20, 100]",
                ],
            )
        )


@pytest.mark.parametrize(
    "override, field",
    [
        ("gains.kp=[50, 50]", "gains.kp: must have 3 values"),
        ("gains.kf=[10, 10, 10]", "gains.kf: must have 6 values"),
        ("network.output_scale=[15, 15, 15, 3, 3]", "network.output_scale: must have 9 values"),
        ("trajectory.lambda_final=[5, 0, 0]", "trajectory.lambda_final: must have 6 values"),
        ("trajectory.q2_final_deg=[20, 120, -25]", "trajectory.q2_final_deg: the path"),
        ("plant_parameters.two_link=[1, 2, 3]", "plant_parameters: sets the paper's Table I"),
        ("system=lunar-rover", "system: unknown name 'lunar-rover'"),
    ],
)
def test_config_sizes_follow_the_system(override, field):
    """The fields' sizes at loading; the path at resolving (mm_drake.config.resolve)."""
    with pytest.raises(ConfigError) as error:
        resolve(load_config("three-arms", [override]))
    assert str(error.value).startswith(field), str(error.value)
