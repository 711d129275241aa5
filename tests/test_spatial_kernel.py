"""The compiled rigid-body kernels (mm_drake.chain.spatial_kernel) and the spatial team's compiled
evaluations (mm_drake.teams.spatial) against MultibodyPlant: M, h, the frames' poses, spatial
velocity
Jacobians and bias accelerations at random states and inertial values, on the shipped
spatial-pair, its SDF variant, a branching tree of revolute, prismatic and weld joints with
massless bodies and offset frames, and (when example-robot-data is installed) a UR5 and a Panda;
then Newton's Omega, eq. (3), eq. (6) and the plant's solution against the MultibodyPlant path
(mm_drake.teams.spatial_calculator), and one compiled specialisation per kernel."""

import pathlib
from importlib import metadata

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    JacobianWrtVariable,
    PrismaticJoint,
    RevoluteJoint,
    RotationalInertia,
    SpatialInertia,
    UnitInertia,
    WeldJoint,
)

from mm_drake.chain import spatial_kernel
from mm_drake.chain.spatial_kernel import (
    TreeError,
    bias_term,
    frame_bias,
    frame_jacobian,
    frame_pose,
    inertial_values,
    inertias,
    kinematics,
    mass_matrix,
    pack,
    rates,
    read_tree,
    unpack,
)
from mm_drake.teams import spatial
from mm_drake.teams.planar import load_team
from mm_drake.teams.spatial_calculator import CalculatorTeam, load_calculator_team

TOLERANCE = 1e-12
KV = JacobianWrtVariable.kV


def kernel_results(plant, bodies, frames, columns, q, qdot, params):
    """(M, h, [(R_WF, p_WF, J_F, a_F)]) of the compiled kernels, q, qdot and columns in team
    order."""
    tree = unpack(*pack(read_tree(plant, bodies, frames, columns)))
    R, p, S = kinematics(tree, q)
    v, a = rates(tree, S, qdot)
    Y = inertias(tree, R, p, params)
    out = []
    for k in range(len(frames)):
        R_WF, p_WF = frame_pose(tree, R, p, k)
        out.append((R_WF, p_WF, frame_jacobian(tree, S, p_WF, k), frame_bias(tree, v, a, p_WF, k)))
    return mass_matrix(tree, S, Y), bias_term(tree, S, v, a, Y), out


def plant_results(plant, bodies, frames, order, q, qdot, params):
    """The same from MultibodyPlant (order: the plant position of each team column)."""
    context = plant.CreateDefaultContext()
    for body, values in zip(bodies, np.reshape(params, (-1, spatial.INERTIAL_SIZE))):
        massless = SpatialInertia(0.0, np.zeros(3), UnitInertia(0.0, 0.0, 0.0))
        inertia = spatial.spatial_inertia(values) if values[0] else massless
        body.SetSpatialInertiaInBodyFrame(context, inertia)
    x = np.empty(2 * len(order))
    x[order], x[len(order) + order] = q, qdot
    plant.SetPositionsAndVelocities(context, x)
    world = plant.world_frame()
    M = plant.CalcMassMatrix(context)[np.ix_(order, order)]
    h = (plant.CalcBiasTerm(context) - plant.CalcGravityGeneralizedForces(context))[order]
    out = []
    for frame in frames:
        X = frame.CalcPoseInWorld(context)
        J = plant.CalcJacobianSpatialVelocity(context, KV, frame, np.zeros(3), world, world)
        a = plant.CalcBiasSpatialAcceleration(context, KV, frame, np.zeros(3), world, world)
        out.append((X.rotation().matrix(), X.translation(), J[:, order], a.get_coeffs()))
    return M, h, out


def assert_kernels_match(plant, bodies, frames, rng, states=4, params=None, spread=2.0):
    """Kernels against MultibodyPlant at `states` random states (team order a permutation of
    the plant's) for the bodies' default inertias and for random ones."""
    n = plant.num_positions()
    order = rng.permutation(n)
    columns = {int(position): j for j, position in enumerate(order)}
    default = np.concatenate([inertial_values(b.default_spatial_inertia()) for b in bodies])
    worst = 0.0
    for _ in range(states):
        q, qdot = rng.uniform(-spread, spread, n), rng.uniform(-spread, spread, n)
        others = [random_inertias(rng, len(bodies))] if params is None else params
        for values in [default, *others]:
            ours = kernel_results(plant, bodies, frames, columns, q, qdot, values)
            theirs = plant_results(plant, bodies, frames, order, q, qdot, values)
            for a, b in zip(ours[:2], theirs[:2]):
                np.testing.assert_allclose(a, b, rtol=TOLERANCE, atol=TOLERANCE)
                worst = max(worst, np.abs(a - b).max())
            for mine, drake in zip(ours[2], theirs[2]):
                for a, b in zip(mine, drake):
                    np.testing.assert_allclose(a, b, rtol=TOLERANCE, atol=TOLERANCE)
                    worst = max(worst, np.abs(a - b).max())
    return worst


def random_inertias(rng, count: int) -> np.ndarray:
    """Physically valid inertial values: mass, centre of mass, a central inertia R diag R^T."""
    rows = []
    for _ in range(count):
        moments = rng.uniform(0.01, 0.2, 3)
        moments[2] = rng.uniform(abs(moments[0] - moments[1]) + 1e-3, moments[0] + moments[1])
        R = RollPitchYaw(rng.uniform(-np.pi, np.pi, 3)).ToRotationMatrix().matrix()
        central = R @ np.diag(moments) @ R.T
        rows.append(
            np.concatenate(
                [
                    [rng.uniform(0.2, 5.0)],
                    rng.uniform(-0.1, 0.1, 3),
                    np.diag(central),
                    [central[0, 1], central[0, 2], central[1, 2]],
                ]
            )
        )
    return np.concatenate(rows)


def test_kernels_against_multibody_plant_on_spatial_pair(rng):
    team = load_team("spatial-pair")
    model = team.model
    frames = [f for pair in zip(model.targets, team._grasps) for f in pair]
    worst = assert_kernels_match(model.plant, model.bodies, frames, rng)
    print(f"\nspatial-pair: largest difference {worst:.2g}")


def branching_plant():
    """A tree that is no serial chain: a torso on a revolute joint, a weld to a massless
    shoulder, two branches from it (one through a prismatic joint), a body welded at an offset
    at the end of a branch, a body welded to the world, a frame on the welded body; gravity not
    along z. (plant, the bodies whose inertias vary, frames)."""
    plant = MultibodyPlant(0.0)

    def pose(rpy, xyz):
        return RigidTransform(RollPitchYaw(rpy), xyz)

    def body(name, mass):
        if mass == 0.0:
            return plant.AddRigidBody(
                name, SpatialInertia(0.0, np.zeros(3), UnitInertia(0.0, 0.0, 0.0))
            )
        central = RotationalInertia(0.03, 0.04, 0.05, 0.001, -0.002, 0.003)
        inertia = SpatialInertia.MakeFromCentralInertia(mass, [0.02, -0.01, 0.05], central)
        return plant.AddRigidBody(name, inertia)

    def frame(name, parent, X):
        return plant.AddFrame(FixedOffsetFrame(name, parent.body_frame(), X))

    def weld(name, parent, child, X):
        plant.AddJoint(WeldJoint(name, parent.body_frame(), child.body_frame(), X))

    base, torso, shoulder = body("base", 3.0), body("torso", 4.0), body("shoulder", 0.0)
    upper, slider, fore = body("upper", 2.0), body("slider", 1.0), body("fore", 1.5)
    hand, tool = body("hand", 0.7), body("tool", 0.3)
    weld("base_weld", plant.world_body(), base, pose([0.1, 0, 0], [0, 0, 0.2]))
    F0 = frame("F0", base, pose([0, 0.2, 0], [0.1, 0, 0.3]))
    plant.AddJoint(RevoluteJoint("j_torso", F0, torso.body_frame(), [0.0, 0.0, 1.0]))
    weld("w_shoulder", torso, shoulder, pose([0.3, -0.2, 0.1], [0, 0.1, 0.4]))
    F1 = frame("F1", shoulder, pose([0, 0, 0.5], [0.2, 0, 0]))
    M1 = frame("M1", upper, pose([0.1, 0, 0], [0, 0, -0.05]))  # the child frame offset
    plant.AddJoint(RevoluteJoint("j_upper", F1, M1, [0.0, 0.6, 0.8]))
    F2 = frame("F2", shoulder, pose([0, 0, -0.5], [-0.2, 0, 0]))
    plant.AddJoint(PrismaticJoint("j_slider", F2, slider.body_frame(), [1.0, 0.0, 0.0]))
    F3 = frame("F3", upper, pose([0, 0, 0], [0, 0, 0.4]))
    plant.AddJoint(RevoluteJoint("j_fore", F3, fore.body_frame(), [1.0, 0.0, 0.0]))
    F4 = frame("F4", slider, pose([0.4, 0, 0], [0.3, 0, 0]))
    plant.AddJoint(RevoluteJoint("j_hand", F4, hand.body_frame(), [0.0, 1.0, 0.0]))
    weld("w_tool", fore, tool, pose([0, 0.5, 0], [0, 0, 0.25]))
    tip = frame("tip", tool, pose([0.2, 0.1, -0.3], [0.05, 0.02, 0.1]))
    on_base = frame("on_base", base, pose([0, 0, 0], [0.1, 0.1, 0.1]))
    plant.mutable_gravity_field().set_gravity_vector([0.5, -1.0, -9.81])
    plant.Finalize()
    bodies = [torso, shoulder, upper, slider, fore, hand]  # the tool keeps its inertia
    frames = [tip, hand.body_frame(), on_base, shoulder.body_frame(), fore.body_frame()]
    return plant, bodies, frames


def test_kernels_on_a_branching_tree_with_prismatic_and_weld_joints(rng):
    plant, bodies, frames = branching_plant()
    assert plant.num_positions() == 5
    params = random_inertias(rng, len(bodies))
    params[spatial.INERTIAL_SIZE : 2 * spatial.INERTIAL_SIZE] = 0.0  # the massless shoulder
    worst = assert_kernels_match(plant, bodies, frames, rng, states=6, params=[params])
    print(f"\nbranching tree: largest difference {worst:.2g}")


def test_a_joint_the_kernels_do_not_take_is_named():
    plant = MultibodyPlant(0.0)
    plant.AddRigidBody("free", SpatialInertia(1.0, np.zeros(3), UnitInertia(0.1, 0.1, 0.1)))
    plant.Finalize()  # the body gets a floating (quaternion) joint
    with pytest.raises(TreeError, match="joint .* is quaternion_floating; the compiled kernels"):
        read_tree(plant, [], [], {})


def _robot_plant(urdf, base_link, tip):
    """A robot of example-robot-data (skipped when it is not installed), its base welded to the
    world unless the model does (the UR5's `world` link): (plant, its bodies, [the tip frame,
    the base frame])."""
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed (pip install example-robot-data)")
    share = pathlib.Path(dist.locate_file("cmeel.prefix/share/example-robot-data"))
    plant = MultibodyPlant(0.0)
    parser = Parser(plant)
    parser.package_map().Add("example-robot-data", str(share))
    (instance,) = parser.AddModels(str(share / "robots" / urdf))
    joints = [plant.get_joint(j) for j in plant.GetJointIndices(instance)]
    if not any(j.parent_body().index() == plant.world_body().index() for j in joints):
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(base_link, instance))
    plant.Finalize()
    bodies = [plant.get_body(b) for b in plant.GetBodyIndices(instance)]
    frames = [plant.GetFrameByName(tip, instance), plant.GetFrameByName(base_link, instance)]
    return plant, bodies, frames


@pytest.mark.parametrize(
    "name, urdf, base, tip",
    [
        ("ur5", "ur_description/urdf/ur5_robot.urdf", "base_link", "tool0"),
        ("panda", "panda_description/urdf/panda.urdf", "panda_link0", "panda_hand"),
    ],
)
def test_kernels_on_example_robot_data_arms(rng, name, urdf, base, tip):
    plant, bodies, frames = _robot_plant(urdf, base, tip)
    worst = assert_kernels_match(plant, bodies, frames, rng, states=3)
    print(f"\n{name} ({plant.num_positions()} joints): largest difference {worst:.2g}")


# ---------------------------------------------------------------- the team's evaluations


@pytest.fixture(scope="module")
def pair():
    """(compiled spatial-pair, the MultibodyPlant path)."""
    return load_team("spatial-pair"), load_calculator_team("spatial-pair")


def test_terms_against_the_multibody_plant_path(pair, rng):
    team, calculator = pair
    assert isinstance(calculator, CalculatorTeam) and not isinstance(team, CalculatorTeam)
    n = team.sizes.joints
    for _ in range(4):
        q, qdot = rng.uniform(-2.0, 2.0, n), rng.uniform(-2.0, 2.0, n)
        for params in (team.true_parameters, team.nominal_parameters, team.parameters(0.7)):
            for a, b in zip(team.terms(q, qdot, params), calculator.terms(q, qdot, params)):
                np.testing.assert_allclose(a, b, rtol=TOLERANCE, atol=TOLERANCE)
        for a, b in zip(team.residual_and_jacobian(q), calculator.residual_and_jacobian(q)):
            np.testing.assert_allclose(a, b, rtol=TOLERANCE, atol=TOLERANCE)


def test_omega_reduced_model_and_control_law_against_the_multibody_plant_path(pair, rng):
    team, calculator = pair
    q2 = np.radians([10.0, 20.0, 88.0, 8.0, -12.0, 6.0])
    guess = team.start + 0.05 * rng.standard_normal(team.sizes.joints)
    q = team.solve_closure(q2, guess)
    np.testing.assert_allclose(q, calculator.solve_closure(q2, guess), rtol=0, atol=1e-12)
    assert np.abs(team.residual(q)).max() <= 1e-13
    q2dot = rng.standard_normal(6)
    for a, b in zip(
        team.manifold_model(q, q2dot, team.nominal_parameters),
        calculator.manifold_model(q, q2dot, team.nominal_parameters),
    ):
        np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-11)
    x = np.concatenate([q, rng.standard_normal(12)])
    r = np.concatenate([q2, rng.standard_normal(18), [10.0, -2.0, -9.81, 0.3, -0.2, 0.1]])
    v, gains = rng.standard_normal(12), (np.full(6, 50.0), np.full(6, 15.0), np.full(6, 10.0))
    ours = team.controller_model(x, r, v, guess, team.nominal_parameters, gains)
    theirs = calculator.controller_model(x, r, v, guess, team.nominal_parameters, gains)
    for a, b in zip(ours, theirs):
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-10)
    tau, G = ours[1], ours[2]
    np.testing.assert_allclose(
        team.plant_outputs(x, tau, G, team.true_parameters, 20.0),
        calculator.plant_outputs(x, tau, G, team.true_parameters, 20.0),
        rtol=1e-10,
        atol=1e-10,
    )


def test_newton_failure_is_the_same_pose_error(pair):
    team, calculator = pair
    far = np.radians([0.0, 80.0, -60.0, 0.0, 0.0, 0.0])  # the box out of the right arm's reach
    messages = []
    for t in (team, calculator):
        with pytest.raises(spatial.PoseError) as error:
            t.solve_closure(far, t.start)
        messages.append(str(error.value).split("(largest")[0])
    assert messages[0] == messages[1] and "did not close the chain" in messages[0]


def test_one_compiled_specialisation_per_kernel(pair, rng):
    """The shipped team's evaluations compile each kernel once (the types never vary: a list,
    a read-only array as a Drake context's state is, all become the same)."""
    team, _ = pair
    q = team.closed_chain_pose(np.radians([10.0, 20.0, 88.0, 8.0, -12.0, 6.0]))
    x = np.concatenate([q, np.zeros(12)])
    gains = (np.full(6, 50.0), np.full(6, 15.0), np.full(6, 10.0))
    team.controller_model(x, np.zeros(30), np.zeros(12), q, team.nominal_parameters, gains)
    team.plant_outputs(x, np.zeros(12), np.zeros((12, 6)), team.true_parameters, 20.0)
    read_only = x.copy()
    read_only.flags.writeable = False
    team.plant_outputs(read_only, np.zeros(12), np.zeros((12, 6)), team.true_parameters, 20.0)
    team.terms(q, np.zeros(12), list(team.true_parameters))  # a list: converted, same types
    counts = {}
    for module in (spatial_kernel, spatial):
        for name in dir(module):
            kernel = getattr(module, name)
            if hasattr(kernel, "signatures") and kernel.__module__ == module.__name__:
                counts[f"{module.__name__}.{name}"] = len(kernel.signatures)
    used = {k: c for k, c in counts.items() if c}
    assert (
        "mm_drake.teams.spatial._controller_model" in used
        and "mm_drake.chain.spatial_kernel.kinematics" in used
    )
    twice = {k: c for k, c in used.items() if c > 1}
    assert not twice, twice
