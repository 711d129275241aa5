"""Real robots from their published files (mm_drake.teams.arm_models, mm_drake/teams/ur5-pair.yaml,
panda-pair.yaml, baxter.yaml from example-robot-data, unmodified): world links, massless frames,
grasp frames by name, held joints, package:// URIs, arms sharing one model; every problem a
file can have as one line; the start pose search (mm_drake.teams.start_pose, `mm-drake pose`); and,
for each shipped real team, the plant against Drake's discrete MultibodyPlant holding the grasp
with a weld constraint (SAP) and against the energy balance under gravity."""

import math
import pathlib

import numpy as np
import pytest
import yaml
from pydrake.systems.analysis import Simulator, SimulatorConfig

from mm_drake.config.resolve import resolve
from mm_drake.config.schema import ConfigError, load_config
from mm_drake.teams.description import TEAM_DIR
from mm_drake.teams.planar import load_team
from mm_drake.teams.spatial import build_model, transform
from mm_drake.teams.spatial_description import example_robot_data, load_spatial_description

ARM6 = (TEAM_DIR / "../models/arm6.urdf").resolve()
UR5 = "robots/ur_description/urdf/ur5_robot.urdf"
pytestmark = pytest.mark.skipif(example_robot_data() is None, reason="example-robot-data")


def changed(tmp_path, change, name="spatial-pair", model_text=None) -> str:
    """The shipped description `name` changed by change(data), in a temporary file; model
    paths made absolute, or (model_text) both arms on a copy of arm6.urdf changed by it."""
    data = yaml.safe_load((TEAM_DIR / f"{name}.yaml").read_text())
    for arm in data["arms"]:
        if "model" in arm and not arm["model"].startswith("package://"):
            arm["model"] = str((TEAM_DIR / arm["model"]).resolve())
    if model_text is not None:
        (tmp_path / "arm.urdf").write_text(model_text(ARM6.read_text()))
        for arm in data["arms"]:
            arm["model"] = str(tmp_path / "arm.urdf")
    change(data)
    path = tmp_path / "changed.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def refused(path) -> str:
    with pytest.raises(ConfigError) as error:
        load_config("spatial-pair", [f"system={path}"])
    text = str(error.value)
    assert "\n" not in text, text
    return text


# ---------------------------------------------------------------- the published files


def test_ur5_pair_reads_the_installed_file_unmodified():
    """Both UR5s from the package's own ur5_robot.urdf: its world link placed by the base pose,
    its massless frames (ee_link, base, tool0) left out of the parameters, the grasp frame on
    tool0 (0.0823 m beyond wrist_3_link along its y)."""
    d = load_spatial_description("ur5-pair")
    assert all(d.model_path(arm) == example_robot_data() / UR5 for arm in d.arms)
    team = load_team("ur5-pair")
    names = [b.name() for b in team.model.bodies]
    assert names[:6] == [
        "shoulder_link",
        "upper_arm_link",
        "forearm_link",
        "wrist_1_link",
        "wrist_2_link",
        "wrist_3_link",
    ]
    assert len(names) == 13 and not {"ee_link", "tool0", "base", "world"} & set(names)
    plant, context = team.model.plant, team.model.plant.CreateDefaultContext()
    q = np.radians(np.arange(12) * 7.0)
    plant.SetPositions(context, q[np.argsort(team.model.q_index)])
    for arm, model in zip(d.arms, team.model.arms):
        base_link = plant.GetBodyByName("base_link", model.instance)
        X = base_link.EvalPoseInWorld(context)
        assert np.allclose(X.GetAsMatrix4(), transform(arm.base).GetAsMatrix4(), atol=1e-14)
        tool0 = plant.GetFrameByName("tool0", model.instance).CalcPoseInWorld(context)
        grasp = model.grasp.CalcPoseInWorld(context)
        assert np.allclose(tool0.GetAsMatrix4(), grasp.GetAsMatrix4(), atol=1e-14)
        wrist = plant.GetBodyByName("wrist_3_link", model.instance).EvalPoseInWorld(context)
        offset = wrist.inverse() @ tool0
        assert np.allclose(offset.translation(), [0.0, 0.0823, 0.0], atol=1e-12)


def test_a_world_link_is_placed_by_the_base_pose(tmp_path):
    """arm6 given a world link joined 0.2 m below its base_link and turned by 90 deg: the base
    link sits at base pose * that joint's origin."""

    def world(text):
        return text.replace(
            "</robot>",
            '<link name="world"/><joint name="world_joint" type="fixed"><parent link="world"/>'
            '<child link="base_link"/><origin xyz="0 0 0.2" rpy="0 0 1.5707963267948966"/>'
            "</joint></robot>",
        )

    path = changed(tmp_path, lambda d: None, model_text=world)
    d = load_spatial_description(path)
    model = build_model(d)
    context = model.plant.CreateDefaultContext()
    for arm, arm_model in zip(d.arms, model.arms):
        X = model.plant.GetBodyByName("base_link", arm_model.instance).EvalPoseInWorld(context)
        expected = transform(arm.base).GetAsMatrix4() @ np.array(
            [[0.0, -1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.2], [0, 0, 0, 1]]
        )
        assert np.allclose(X.GetAsMatrix4(), expected, atol=1e-12)


def test_panda_fingers_are_held_where_stated():
    """The Panda's prismatic finger joints are welds at 4 cm (the plant's positions are the 14
    arm joints); each finger's origin sits 4 cm from the hand along the joint's axis."""
    team = load_team("panda-pair")
    plant = team.model.plant
    assert plant.num_positions() == 14 and team.sizes.independent == 8
    context = plant.CreateDefaultContext()
    for model in team.model.arms:
        hand = plant.GetBodyByName("panda_hand", model.instance).EvalPoseInWorld(context)
        for finger, sign in (("panda_leftfinger", 1.0), ("panda_rightfinger", -1.0)):
            X = plant.GetBodyByName(finger, model.instance).EvalPoseInWorld(context)
            offset = (hand.inverse() @ X).translation()
            assert np.allclose(offset, [0.0, sign * 0.04, 0.0584], atol=1e-12), offset


def test_config_system_path_is_relative_to_the_config_file(tmp_path):
    """A config in a folder naming `system: teams/mine.yaml` finds it there, from any working
    directory."""
    (tmp_path / "teams").mkdir()
    (tmp_path / "teams" / "mine.yaml").write_text(
        pathlib.Path(changed(tmp_path, lambda d: d.update(name="mine"))).read_text()
    )
    config = yaml.safe_load((TEAM_DIR / "../configs/spatial-pair.yaml").read_text())
    config["system"] = "teams/mine.yaml"
    (tmp_path / "mine.yaml").write_text(yaml.safe_dump(config))
    assert load_config(str(tmp_path / "mine.yaml")).team().name == "mine"


# ---------------------------------------------------------------- one line for each problem


def _negative_mass(text):
    return text.replace('<mass value="2.5"/>', '<mass value="-2.5"/>')


def _bad_inertia(text):  # izz > ixx + iyy: no body has that
    return text.replace(
        'ixx="0.0220833" ixy="0" ixz="0" iyy="0.0220833" iyz="0" izz="0.0015"',
        'ixx="0.0220833" ixy="0" ixz="0" iyy="0.0220833" iyz="0" izz="0.5"',
    )


def _negative_inertia(text):
    return text.replace('izz="0.0015"', 'izz="-0.0015"')


def _nan_origin(text):
    return text.replace(
        '<origin xyz="0 0 0.4" rpy="0 0 0"/>', '<origin xyz="0 nan 0.4" rpy="0 0 0"/>'
    )


def _zero_lengths(text):
    for length in ("0.1", "0.16", "0.4", "0.32", "0.08"):
        text = text.replace(
            f'<origin xyz="0 0 {length}" rpy="0 0 0"/>\n    <axis',
            '<origin xyz="0 0 0" rpy="0 0 0"/>\n    <axis',
        )
    return text


def _massless_tip(text):
    return text.replace('<mass value="1"/>', '<mass value="0"/>').replace(
        'ixx="0.00104167" ixy="0" ixz="0" iyy="0.00104167" iyz="0" izz="0.00166667"',
        'ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"',
    )


def _gripper(text):  # a prismatic finger on link6
    return text.replace(
        "</robot>",
        '<link name="finger"><inertial><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" '
        'iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link><joint name="finger_joint" '
        'type="prismatic"><parent link="link6"/><child link="finger"/><axis xyz="0 1 0"/>'
        '<limit lower="0" upper="0.04" effort="10" velocity="0.1"/></joint></robot>',
    )


def _planar(text):
    return _gripper(text).replace('type="prismatic"', 'type="planar"')


BAD_MODELS = [
    (_negative_mass, lambda d: None, "arms[0].model: Drake's Parser warns of"),
    (_bad_inertia, lambda d: None, "arms[0].model: Drake's Parser warns of"),
    (_negative_inertia, lambda d: None, "arms[0].model: Drake's Parser warns of"),
    (_nan_origin, lambda d: None, "arms[0].model: Drake's Parser could not read"),
    (_massless_tip, lambda d: None, "arms[1].model: joint 'joint6' moves only massless links"),
    (_gripper, lambda d: None, "arms[0].hold: joint 'finger_joint' (prismatic) is off the"),
    (
        _gripper,
        lambda d: [a.update(hold=[{"joint": "finger_joint", "position": 0.06}]) for a in d["arms"]],
        "arms[0].hold[0].position: 0.06 m is outside joint 'finger_joint''s limits [0, 0.04] m",
    ),
    (
        _gripper,
        lambda d: [a.update(hold=[{"joint": "nose", "position": 1.0}]) for a in d["arms"]],
        "arms[0].hold[0].joint: 'nose' is not a joint off the arms' chains; those are: "
        "finger_joint",
    ),
    (
        _planar,
        lambda d: [a.update(hold=[{"joint": "finger_joint", "position": 0.0}]) for a in d["arms"]],
        "arms[0].hold[0].joint: 'finger_joint' is a planar joint; allowed: revolute or prismatic",
    ),
    (
        lambda t: t,
        lambda d: d["arms"][1]["grasp"].update(frame="flange"),
        "arms[1].grasp.frame: the model has no frame 'flange'; its frames:",
    ),
]


@pytest.mark.parametrize(
    "model_text, change, message",
    BAD_MODELS,
    ids=[m.split(":")[0] + str(i) for i, (_, _, m) in enumerate(BAD_MODELS)],
)
def test_a_bad_model_file_is_one_line(tmp_path, model_text, change, message):
    text = refused(changed(tmp_path, change, model_text=model_text))
    assert message in text, text


@pytest.mark.parametrize(
    "change, message",
    [
        (
            lambda d: d["arms"][0].update(model="package://nowhere/arm.urdf"),
            "arms[0].model: unknown package 'nowhere' in 'package://nowhere/arm.urdf'; known:",
        ),
        (
            lambda d: d.update(packages=[{"name": "mine", "path": "no/such/folder"}]),
            "packages[0].path: must be a folder",
        ),
        (lambda d: d["arms"][1].update(shares="nose"), "arms[1].shares: must name an earlier arm"),
        (
            lambda d: d["arms"][1].update(shares="left"),
            "arms[1]: an arm that shares 'left''s model takes its model and base from it",
        ),
        (
            lambda d: d["object"].update(inertia=[0.01, 0.01, 0.5, 0.0, 0.0, 0.0]),
            "object.inertia: [0.01, 0.01, 0.5, 0.0, 0.0, 0.0] kg m^2 is not a physical inertia",
        ),
    ],
)
def test_a_bad_robot_field_is_one_line(tmp_path, change, message):
    text = refused(changed(tmp_path, change))
    assert message in text, text


def test_a_package_folder_of_the_description_resolves_model_and_meshes(tmp_path):
    """`packages: [{name: mine, path: pkg}]` beside the description: package://mine/arm.urdf."""
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "arm.urdf").write_text(ARM6.read_text())

    def use(d):
        d["packages"] = [{"name": "mine", "path": "pkg"}]
        for arm in d["arms"]:
            arm["model"] = "package://mine/arm.urdf"

    team = load_team(changed(tmp_path, use))
    assert np.allclose(team.true_parameters, load_team("spatial-pair").true_parameters)


@pytest.mark.parametrize(
    "model_text, start",
    [(lambda t: t, [0.0] * 6), (_zero_lengths, [0.0, 11.3, 100.0, 0.0, -21.3, 0.0])],
    ids=["straight", "zero-length links"],
)
def test_a_singular_start_is_one_line_naming_the_pose(tmp_path, model_text, start):
    """All-zero angles (both arms straight up) or every link of zero length: J1 singular at the
    start; one line naming q2 (a LinAlgError traceback before)."""

    def change(d):
        for arm in d["arms"]:
            arm["start_deg"] = start

    path = changed(tmp_path, change, model_text=model_text)
    with pytest.raises(ConfigError) as error:
        resolve(
            load_config("spatial-pair", [f"system={path}", f"trajectory.q2_initial_deg={start}"])
        )
    text = str(error.value)
    assert "\n" not in text and "trajectory.q2_initial_deg" in text, text
    assert "q2 = (" in text and ("singular" in text or "did not close" in text), text


# ---------------------------------------------------------------- the start pose


def test_the_pose_search_closes_the_chain_at_the_stated_object_pose():
    from mm_drake.teams.spatial_description import PoseDescription
    from mm_drake.teams.start_pose import find_pose

    team = load_team("ur5-pair")
    pose = PoseDescription(xyz=[0.0, 0.05, 0.45], rpy_deg=[0.0, 0.0, 10.0])
    found = find_pose(team, pose, starts=12)
    assert np.abs(team.residual(found.q)).max() < 1e-12
    assert np.allclose(team.object_point(found.q), pose.xyz, atol=1e-5)
    assert np.all(found.q >= team._lower) and np.all(found.q <= team._upper)
    assert found.sigma > 0.05 and found.closed >= 1
    team.check_pose(found.q2(), found.q)  # away from singular poses and limits


def test_the_pose_command_prints_yaml_to_paste(capsys):
    from mm_drake.cli import main

    code = main(["pose", "ur5-pair", "--xyz", "0", "0", "0.45", "--starts", "8"])
    out = capsys.readouterr().out
    assert code == 0, out
    data = yaml.safe_load(out)
    assert [a["name"] for a in data["arms"]] == ["left", "right"]
    team = load_team("ur5-pair")
    q = np.radians(np.concatenate([a["start_deg"] for a in data["arms"]]))
    assert np.abs(team.residual(q)).max() < 1e-4  # angles rounded to 1e-3 deg
    assert np.allclose(np.radians(data["q2_deg"]), q[:6])


def test_the_pose_command_refuses_an_unreachable_pose_in_one_line(capsys):
    from mm_drake.cli import main

    code = main(["pose", "ur5-pair", "--xyz", "0", "0", "5", "--starts", "2"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "no closed pose" in err and "\n" not in err, err


# ---------------------------------------------------------------- the task as object poses


def object_pose(team, q):
    """(xyz m, rpy_deg) of the object's frame at q (team order), by Drake's MultibodyPlant."""
    from pydrake.math import RollPitchYaw

    plant = team.model.plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, np.asarray(q)[np.argsort(team.model.q_index)])
    X = team.model.object_body.body_frame().CalcPoseInWorld(context)
    rpy = np.degrees(RollPitchYaw(X.rotation()).vector())
    return [float(x) for x in X.translation()], [float(x) for x in rpy]


def posed(name, team, q_start, q_end):
    """The config `name` with its task stated as the object's poses at q_start and q_end,
    resolved (the poses solved: mm_drake.config.resolve)."""
    (xyz0, rpy0), (xyz1, rpy1) = object_pose(team, q_start), object_pose(team, q_end)
    zeros = [0.0] * team.sizes.independent  # replaced by the poses
    config = load_config(
        name,
        [
            f"trajectory.object_initial_xyz={xyz0}",
            f"trajectory.object_initial_rpy_deg={rpy0}",
            f"trajectory.object_final_xyz={xyz1}",
            f"trajectory.object_final_rpy_deg={rpy1}",
            f"trajectory.q2_initial_deg={zeros}",
            f"trajectory.q2_final_deg={zeros}",
        ],
    )
    assert config.trajectory.q2_initial_deg == zeros  # loading checks; resolving solves
    return resolve(config).config


@pytest.mark.parametrize("name", ["ur5-pair", "spatial-pair"])
def test_a_task_stated_as_object_poses_gives_back_the_shipped_q2(name):
    """With as many independent joints as the object's pose has freedoms, the poses of the
    shipped task's start and end give back its q2 (to rounding)."""
    team, shipped = load_team(name), load_config(name).trajectory
    q_start = team.closed_chain_pose(np.radians(shipped.q2_initial_deg))
    q_end = team.solve_closure(np.radians(shipped.q2_final_deg), q_start)
    t = posed(name, team, q_start, q_end).trajectory
    assert np.abs(np.subtract(t.q2_initial_deg, shipped.q2_initial_deg)).max() < 1e-9
    assert np.abs(np.subtract(t.q2_final_deg, shipped.q2_final_deg)).max() < 1e-9


def test_a_redundant_team_takes_the_closed_pose_nearest_its_start():
    """Panda pair (8 independent joints for 6 freedoms): the object at the stated poses, to
    1e-9, the chain closed; the start's joints nearer the description's start_deg than the
    shipped start's (the self-motion taken least), each within the URDF's limits."""
    name = "panda-pair"
    team, shipped = load_team(name), load_config(name).trajectory
    q_start = team.closed_chain_pose(np.radians(shipped.q2_initial_deg))
    q_end = team.solve_closure(np.radians(shipped.q2_final_deg), q_start)
    t = posed(name, team, q_start, q_end).trajectory
    found_start = team.closed_chain_pose(np.radians(t.q2_initial_deg))
    found_end = team.solve_closure(np.radians(t.q2_final_deg), found_start)
    for found, q in ((found_start, q_start), (found_end, q_end)):
        (xyz, rpy), (want_xyz, want_rpy) = object_pose(team, found), object_pose(team, q)
        assert np.abs(np.subtract(xyz, want_xyz)).max() < 1e-9
        assert np.abs(np.subtract(rpy, want_rpy)).max() < 1e-7
        assert np.abs(team.residual(found)).max() < 1e-12
        assert np.all(found >= team._lower) and np.all(found <= team._upper)
    assert np.linalg.norm(found_start - team.start) <= np.linalg.norm(q_start - team.start) + 1e-9
    # the end nearest the start: the step to it has no part along the self-motion (the null
    # space of the object's and the grasps' Jacobians) to the solver's tolerance
    from pydrake.multibody.tree import JacobianWrtVariable
    from scipy.linalg import null_space

    plant = team.model.plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, found_end[np.argsort(team.model.q_index)])
    world = plant.world_frame()
    J_object = plant.CalcJacobianSpatialVelocity(
        context, JacobianWrtVariable.kQDot, team.model.object_body.body_frame(), np.zeros(3),
        world, world,
    )[:, team.model.q_index]  # fmt: skip
    N = null_space(np.vstack([J_object, team.residual_and_jacobian(found_end)[1]]))
    step = found_end - found_start
    assert N.shape[1] == 2 and np.linalg.norm(N.T @ step) < 1e-4 * np.linalg.norm(step)


@pytest.mark.parametrize(
    "sets, field, words",
    [
        (["trajectory.object_initial_xyz=[0, 0]"], "object_initial_xyz", "3 values or none"),
        (["trajectory.object_final_rpy_deg=[0, 0, 5]"], "object_final_rpy_deg", "without"),
        (["trajectory.object_initial_xyz=[0, 0, .nan]"], "object_initial_xyz[2]", "nan"),
        (["trajectory.object_final_xyz=[3, 0, 0.5]"], "object_final_xyz", "no closed pose"),
        (["trajectory.object_initial_xyz=[0, 0, 4]"], "object_initial_xyz", "no closed pose"),
    ],
)
def test_a_bad_object_pose_is_one_line_naming_the_field(sets, field, words):
    with pytest.raises(ConfigError) as error:
        resolve(load_config("ur5-pair", sets))
    message = str(error.value)
    assert message.startswith(f"trajectory.{field}") and words in message.lower(), message
    assert "\n" not in message


def test_run_check_resolves_the_pose_and_refuses_one_out_of_reach_with_exit_2(tmp_path, capsys):
    """Loading checks the fields only; `mm-drake run --check` calls the resolving step, so a
    pose out of reach is one line naming the field, exit 2, nothing written."""
    from mm_drake.cli import main

    sets = ["trajectory.object_initial_xyz=[0, 0, 4]"]
    load_config("ur5-pair", sets)  # the fields are fine
    out = tmp_path / "run"
    argv = ["run", "--check", "--config", "ur5-pair", "--out", str(out), "--set", sets[0]]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("mm-drake: error: trajectory.object_initial_xyz:"), err
    assert "no closed pose" in err and "\n" not in err and not out.exists()


def test_object_poses_are_for_spatial_teams_only():
    with pytest.raises(ConfigError, match="trajectory.object_initial_xyz: .*spatial teams only"):
        load_config("three-arms", ["trajectory.object_initial_xyz=[0, 0, 0.4]"])


def test_the_pose_command_prints_the_end_of_a_task(capsys):
    """--final-xyz: q2_final_deg, the closed pose nearest the start found, with the object at
    the end pose (to the printed rounding)."""
    from mm_drake.cli import main

    code = main(
        ["pose", "ur5-pair", "--xyz", "0", "0", "0.45", "--starts", "8",
         "--final-xyz", "0.05", "0", "0.5", "--final-rpy-deg", "0", "0", "10"]
    )  # fmt: skip
    out = capsys.readouterr().out
    assert code == 0, out
    data = yaml.safe_load(out)
    team = load_team("ur5-pair")
    q = team.solve_closure(np.radians(data["q2_final_deg"]), team.start)
    xyz, rpy = object_pose(team, q)
    assert np.allclose(xyz, [0.05, 0.0, 0.5], atol=1e-4) and np.allclose(rpy, [0, 0, 10], atol=1e-2)


# ---------------------------------------------------------------- against Drake


def one_second_against_sap(team, push):
    """q(1 s) of the plant alone under constant torques (the holding torques plus `push`)
    and of Drake's discrete plant with a weld constraint (SAP) at 0.1 ms and 1 ms steps; the
    work of the torques and the change of energy."""
    from test_spatial import simulate_plant

    n = team.sizes.joints
    q0 = team.closed_chain_pose(team.start[list(team.independent)])
    tau = team.terms(q0, np.zeros(n), team.true_parameters)[1] + push
    q, qdot, work, _ = simulate_plant(team, q0, tau, 1.0)
    differences = {}
    for step in (1e-3, 1e-4):
        model = build_model(team.description, time_step=step, weld_grasps=True)
        plant = model.plant
        context = plant.CreateDefaultContext()
        order = np.argsort(model.q_index)
        plant.SetPositions(context, q0[order])
        plant.get_applied_generalized_force_input_port().FixValue(context, tau[order])
        Simulator(plant, context).AdvanceTo(1.0)
        differences[step] = math.degrees(
            np.abs(plant.GetPositions(context)[model.q_index] - q).max()
        )
    kinetic0, potential0 = team.energy(q0, np.zeros(n))
    kinetic, potential = team.energy(q, qdot)
    change = kinetic + potential - kinetic0 - potential0
    moved = math.degrees(np.abs(q - q0).max())
    print(
        f"\n{team.name}: moved {moved:.3g} deg in 1 s; SAP weld at 1 ms {differences[1e-3]:.3g} "
        f"deg, at 0.1 ms {differences[1e-4]:.3g} deg from the plant; work {work:.6g} J, "
        f"work - energy change {work - change:.2g} J"
    )
    return moved, differences, work, change, kinetic


REAL_TEAMS = {
    "ur5-pair": np.array(
        [0.1, -0.12, 0.08, 0.02, 0.01, 0.005, -0.06, 0.1, -0.06, 0.01, 0.01, 0.005]
    ),
    "panda-pair": np.array([0.05, -0.06, 0.04, 0.03, 0.01, 0.005, 0.002] * 2),
    "baxter": np.array([0.05, -0.06, 0.04, 0.03, 0.01, 0.005, 0.002] * 2),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(REAL_TEAMS))
def test_real_team_against_a_sap_weld_simulation_and_the_energy_balance(name):
    team = load_team(name)
    moved, differences, work, change, kinetic = one_second_against_sap(team, REAL_TEAMS[name])
    # measured: ur5-pair moved 17.8 deg, 0.0049 deg at 0.1 ms (0.049 at 1 ms); panda-pair 110
    # deg, 0.053 (0.53); baxter 167 deg, 0.083 (0.80): first order in the SAP step
    assert moved > 10.0
    assert differences[1e-4] < 0.1
    assert differences[1e-4] < 0.3 * differences[1e-3]
    assert kinetic > 0.1
    assert abs(work - change) < 1e-6 * max(abs(work), kinetic)


def test_peak_torques_are_the_applied_ones_reconstructed_from_a_log():
    """The plant alone under constant torques for 0.3 s, logged every 5 ms: the motor torques
    rebuilt from the log (M qddot + h + J^T lambda, qddot by finite differences) are the applied
    ones to 1 %, and the peak speeds the logged qdot's."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

    from mm_drake.diagram.closed_loop import make_simulator
    from mm_drake.report.joint_limits import joint_limits, limits_lines, log_peaks
    from mm_drake.systems.cooperative import CooperativePlant

    team = load_team("ur5-pair")
    n = team.sizes.joints
    q0 = team.closed_chain_pose(team.start[list(team.independent)])
    tau = team.terms(q0, np.zeros(n), team.true_parameters)[1] + REAL_TEAMS["ur5-pair"]
    builder = DiagramBuilder()
    plant = builder.AddSystem(CooperativePlant(team))
    source = builder.AddSystem(ConstantVectorSource(tau))
    builder.Connect(source.get_output_port(), plant.GetInputPort("tau"))
    loggers = [LogVectorOutput(plant.GetOutputPort(p), builder, 0.005) for p in ("state", "lambda")]
    diagram = builder.Build()
    simulator = make_simulator(
        diagram,
        SimulatorConfig(
            integration_scheme="runge_kutta3",
            accuracy=1e-8,
            max_step_size=0.005,
            use_error_control=True,
        ),
    )
    plant.SetPose(plant.GetMyMutableContextFromRoot(simulator.get_mutable_context()), q0)
    simulator.Initialize()
    simulator.AdvanceTo(0.3)
    logs = [logger.FindLog(simulator.get_context()) for logger in loggers]
    log = {"times": logs[0].sample_times(), "state": logs[0].data(), "lambda": logs[1].data()}
    speed, torque = log_peaks(team, log)
    np.testing.assert_allclose(torque, np.abs(tau), rtol=1e-2, atol=1e-2)
    assert np.allclose(speed, np.abs(log["state"][n:]).max(axis=1))
    speed_limit, torque_limit = joint_limits(team)
    assert speed_limit[0] == 3.15 and torque_limit[0] == 150.0 and torque_limit[3] == 28.0
    lines = limits_lines(team, {1: log})
    assert lines[0].startswith("- Joint limits (the model files' velocity and effort): within")


# ---------------------------------------------------------------- recordings


def mesh_recording(tmp_path, name="ur5-pair"):
    """figures/trial_0001.html of a short log of the team moving from its start."""
    from mm_drake.viewer.meshcat_scene import write_recordings

    team = load_team(name)
    n = team.sizes.joints
    q0 = team.closed_chain_pose(team.start[list(team.independent)])
    times = np.linspace(0.0, 0.2, 41)
    state = np.vstack([np.outer(q0, np.ones_like(times)), np.zeros((n, 41))])
    force = np.zeros((team.sizes.constraints, 41))
    (tmp_path / "logs").mkdir()
    np.savez_compressed(
        tmp_path / "logs" / "trial_0001.npz",
        times=times,
        state=state,
        **{"lambda": force, "lambda_desired": force},
    )
    (page,) = write_recordings(tmp_path, team)
    return page


@pytest.mark.slow
def test_a_mesh_recording_keeps_each_mesh_once_and_every_command(tmp_path):
    """Two UR5s: Drake's page (about 20 MB: each arm's COLLADA meshes in full) packed to at most
    10 MB, replaying the very same Meshcat commands in the same order."""
    from mm_drake.viewer.meshcat_scene import Replay, recording_html
    from mm_drake.viewer.page_compression import commands

    page = mesh_recording(tmp_path)
    packed = page.read_text()
    team = load_team("ur5-pair")
    with np.load(tmp_path / "logs" / "trial_0001.npz") as data:
        plain, _ = recording_html(Replay.from_log({k: data[k] for k in data.files}, team), team)
    print(f"\nur5-pair recording: {len(plain) / 1e6:.1f} MB -> {len(packed) / 1e6:.1f} MB")
    assert len(plain) > 15e6 and len(packed) <= 10e6
    assert commands(packed) == commands(plain)
    assert b"/drake/arms/left/ur5/upper_arm_link" in b"".join(commands(packed))


@pytest.mark.slow
@pytest.mark.parametrize("name", ["ur5-pair", "panda-pair", "baxter"])
def test_headless_chromium_draws_the_robots_meshes(tmp_path, name):
    """The packed recording of each shipped real team in headless Chromium: its picture differs
    from the same page with the mesh commands left out in thousands of pixels (the arms)."""
    import json
    import re

    from PIL import Image

    from mm_drake.testing.browser import find_browser, screenshot

    if find_browser() is None:
        pytest.skip("no headless Chromium on PATH")
    page = mesh_recording(tmp_path, name)
    text = page.read_text()
    found = re.search(r"const mmCommands = (\[.*?\]);\n", text, re.S)
    kept = [c for c in json.loads(found.group(1)) if not any(isinstance(p, int) for p in c)]
    bare = tmp_path / "bare.html"
    bare.write_text(text[: found.start(1)] + json.dumps(kept) + text[found.end(1) :])
    pictures = [
        np.asarray(Image.open(screenshot(p, tmp_path / f"{p.stem}.png")).convert("RGB"), int)
        for p in (page, bare)
    ]
    changed = (np.abs(pictures[0] - pictures[1]).sum(axis=2) > 30).sum()
    print(f"\npixels the meshes change: {changed}")
    assert changed > 5000


def _results_of(team, log):
    """A stand-in for report.claims' Results: the team and one kept log."""

    class Stub:
        def __init__(self, _):
            self.config = type("C", (), {"team": staticmethod(lambda: team)})()
            self.logged_trials = [1]

        def log(self, trial):
            return log

    return Stub


def test_the_claims_report_the_joint_limits_of_a_team_in_3d_only(monkeypatch):
    """report.claims asks the team's dimension whether to add the limits lines: a spatial
    team's kept logs get them, a planar team's do not (a team attribute the seam removed made
    this silently empty once)."""
    from mm_drake.report import claims

    for name, expected in (("ur5-pair", True), ("three-arms", False)):
        team = load_team(name)
        n = team.sizes.joints
        q0 = team.closed_chain_pose(team.start[list(team.independent)])
        log = {
            "times": np.linspace(0.0, 0.1, 21),
            "state": np.vstack([np.outer(q0, np.ones(21)), np.zeros((n, 21))]),
            "lambda": np.zeros((team.sizes.constraints, 21)),
        }
        monkeypatch.setattr(claims, "Results", _results_of(team, log))
        lines = claims._joint_limits("unused")
        assert bool(lines) == expected, name
        if expected:
            assert lines[0].startswith("- Joint limits")
