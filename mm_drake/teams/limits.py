"""A team's joint limits from its model files: the velocity and effort limits that Drake keeps,
else a URDF joint's `<limit effort=...>` (mm_drake.report.joint_limits reports the peaks against
them; mm_drake.config.tasks rejects a task whose holding torque exceeds them)."""

from __future__ import annotations

import math
import pathlib
import xml.etree.ElementTree as ET

import numpy as np


def joint_limits(team) -> tuple[np.ndarray, np.ndarray]:
    """(velocity limit rad/s, effort limit N m) per team joint: Drake's (the velocity limit,
    an actuator's effort limit), else a URDF joint's `<limit effort=...>` (Drake keeps it only
    for a joint with a transmission); inf where the file gives none."""
    plant, d = team.model.plant, team.description
    effort = {}
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        effort[actuator.joint().index()] = actuator.effort_limit()
    speed, torque = [], []
    for arm, model in zip(d.arms, team.model.arms):
        urdf = _urdf_efforts(d.model_path(arm))
        for joint in model.joints:
            speed.append(joint.velocity_upper_limits()[0])
            torque.append(effort.get(joint.index(), urdf.get(joint.name(), math.inf)))
    return np.array(speed, float), np.array(torque, float)


def _urdf_efforts(path: pathlib.Path) -> dict:
    if path.suffix.lower() != ".urdf":
        return {}
    efforts = {}
    for joint in ET.parse(path).getroot().iter("joint"):
        limit = joint.find("limit")
        if limit is not None and limit.get("effort") is not None:
            try:
                efforts[joint.get("name")] = float(limit.get("effort"))
            except ValueError:
                pass
    return efforts
