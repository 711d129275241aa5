"""Arms from SDF files (Drake's Parser reads both formats): arm6 written as SDFormat 1.9 from its
URDF (by a small converter here: the same links, inertias, joints, axes and limits) gives the
spatial team the same model as the URDF: M, h, phi, J and Jdot qdot at random states, the
inertial parameters, the joint limits, and the drawing plant's visual geometry."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest
import yaml

from mm_drake.teams.description import TEAM_DIR
from mm_drake.teams.planar import load_team
from mm_drake.teams.spatial import build_model
from mm_drake.teams.spatial_description import load_spatial_description


def _pose(origin) -> str:
    if origin is None:
        return "0 0 0 0 0 0"
    return f"{origin.get('xyz', '0 0 0')} {origin.get('rpy', '0 0 0')}"


def _geometry(urdf_geometry) -> str:
    (shape,) = list(urdf_geometry)
    if shape.tag == "box":
        return f"<box><size>{shape.get('size')}</size></box>"
    if shape.tag == "cylinder":
        return (
            f"<cylinder><radius>{shape.get('radius')}</radius>"
            f"<length>{shape.get('length')}</length></cylinder>"
        )
    if shape.tag == "sphere":
        return f"<sphere><radius>{shape.get('radius')}</radius></sphere>"
    raise ValueError(f"no SDF for a URDF {shape.tag}")


def urdf_to_sdf(urdf_text: str) -> str:
    """SDFormat 1.9 of a URDF tree of revolute joints: each joint's frame at its origin in the
    parent link (pose relative_to the parent), each child link's frame at its joint's."""
    robot = ET.fromstring(urdf_text)
    colours = {m.get("name"): m.find("color").get("rgba") for m in robot.findall("material")}
    joint_of = {j.find("child").get("link"): j for j in robot.findall("joint")}
    out = [f'<?xml version="1.0"?>\n<sdf version="1.9"><model name="{robot.get("name")}">']
    for link in robot.findall("link"):
        name = link.get("name")
        out.append(f'<link name="{name}">')
        if name in joint_of:
            out.append(f'<pose relative_to="{joint_of[name].get("name")}">0 0 0 0 0 0</pose>')
        inertial = link.find("inertial")
        i = inertial.find("inertia")
        out.append(
            f"<inertial><pose>{_pose(inertial.find('origin'))}</pose>"
            f"<mass>{inertial.find('mass').get('value')}</mass><inertia>"
            + "".join(f"<{k}>{i.get(k)}</{k}>" for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"))
            + "</inertia></inertial>"
        )
        for k, visual in enumerate(link.findall("visual")):
            material = visual.find("material")
            rgba = (
                colours.get(material.get("name"), "0.5 0.5 0.5 1")
                if material is not None
                else "0.5 0.5 0.5 1"
            )
            out.append(
                f'<visual name="{name}_visual{k}"><pose>{_pose(visual.find("origin"))}</pose>'
                f"<geometry>{_geometry(visual.find('geometry'))}</geometry>"
                f"<material><diffuse>{rgba}</diffuse></material></visual>"
            )
        out.append("</link>")
    for joint in robot.findall("joint"):
        assert joint.get("type") == "revolute"
        limit = joint.find("limit")
        out.append(
            f'<joint name="{joint.get("name")}" type="revolute">'
            f'<pose relative_to="{joint.find("parent").get("link")}">'
            f"{_pose(joint.find('origin'))}</pose>"
            f"<parent>{joint.find('parent').get('link')}</parent>"
            f"<child>{joint.find('child').get('link')}</child>"
            f"<axis><xyz>{joint.find('axis').get('xyz')}</xyz><limit>"
            f"<lower>{limit.get('lower')}</lower><upper>{limit.get('upper')}</upper>"
            f"<effort>{limit.get('effort')}</effort><velocity>{limit.get('velocity')}</velocity>"
            "</limit></axis></joint>"
        )
    out.append("</model></sdf>\n")
    return "\n".join(out)


@pytest.fixture(scope="module")
def teams(tmp_path_factory):
    """(the shipped spatial-pair, the same with both arms from arm6.sdf, its folder)."""
    folder = tmp_path_factory.mktemp("sdf")
    data = yaml.safe_load((TEAM_DIR / "spatial-pair.yaml").read_text())
    urdf = (TEAM_DIR / data["arms"][0]["model"]).resolve()
    (folder / "arm6.sdf").write_text(urdf_to_sdf(urdf.read_text()))
    for arm in data["arms"]:
        arm["model"] = "arm6.sdf"
    (folder / "pair-sdf.yaml").write_text(yaml.safe_dump(data))
    return load_team("spatial-pair"), load_team(str(folder / "pair-sdf.yaml")), folder


def test_an_sdf_arm_gives_the_urdf_arms_dynamics_and_constraints(teams):
    urdf, sdf, _ = teams
    assert sdf.sizes == urdf.sizes
    np.testing.assert_array_equal(sdf.true_parameters, urdf.true_parameters)
    np.testing.assert_array_equal(sdf.parameters(), urdf.parameters())
    rng = np.random.default_rng(7)
    n = urdf.sizes.joints
    for _ in range(5):
        q, qdot = rng.uniform(-1.5, 1.5, n), rng.uniform(-2.0, 2.0, n)
        for params in (urdf.true_parameters, urdf.parameters()):
            for a, b in zip(urdf.terms(q, qdot, params), sdf.terms(q, qdot, params)):
                np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12)


def test_an_sdf_arm_keeps_the_joint_limits_and_draws(teams):
    urdf, sdf, folder = teams
    description = load_spatial_description(str(folder / "pair-sdf.yaml"))
    with_sdf = build_model(description)
    shipped = build_model(load_spatial_description("spatial-pair"))
    for a, b in zip(
        shipped.plant.GetPositionLowerLimits(), with_sdf.plant.GetPositionLowerLimits()
    ):
        assert a == pytest.approx(b, abs=1e-12)
    for a, b in zip(
        shipped.plant.GetPositionUpperLimits(), with_sdf.plant.GetPositionUpperLimits()
    ):
        assert a == pytest.approx(b, abs=1e-12)
    from pydrake.geometry import SceneGraph

    graphs = []
    for d in (load_spatial_description("spatial-pair"), description):
        scene_graph = SceneGraph()
        build_model(d, scene_graph=scene_graph)
        graphs.append(scene_graph.model_inspector().num_geometries())
    assert graphs[0] == graphs[1] > 12
