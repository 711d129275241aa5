"""A team's joint limits and friction from its model files: the velocity and effort limits that
Drake keeps, else a URDF joint's `<limit effort=...>` (mm_drake.report.joint_limits reports the
peaks against them; mm_drake.config.tasks rejects a task whose holding torque exceeds them; the
real loop's saturation, mm_drake.config.loop, applies them), and a URDF joint's
`<dynamics damping friction>` (the real loop's joint friction)."""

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


def has_model_files(team) -> bool:
    """Whether the team comes from model files (a description of URDF/SDFormat arms)."""
    return (
        getattr(team, "model", None) is not None and getattr(team, "description", None) is not None
    )


def joint_friction(team) -> tuple[np.ndarray, np.ndarray]:
    """(viscous N m s/rad, Coulomb N m) per team joint from a URDF joint's `<dynamics
    damping=... friction=...>` (0 where the file gives none, and for a team without model
    files)."""
    n = team.sizes.joints
    if not has_model_files(team):
        return np.zeros(n), np.zeros(n)
    viscous, coulomb = [], []
    d = team.description
    for arm, model in zip(d.arms, team.model.arms):
        dynamics = _urdf_dynamics(d.model_path(arm))
        for joint in model.joints:
            damping, friction = dynamics.get(joint.name(), (0.0, 0.0))
            viscous.append(damping)
            coulomb.append(friction)
    return np.array(viscous, float), np.array(coulomb, float)


def _urdf_joints(path: pathlib.Path) -> list:
    """A URDF's `<joint>` elements (none for another format)."""
    if path.suffix.lower() != ".urdf":
        return []
    return list(ET.parse(path).getroot().iter("joint"))


def _number(text, default: float) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return default


def _urdf_dynamics(path: pathlib.Path) -> dict:
    """joint name -> (damping, friction) of a URDF's `<dynamics>` elements (0 for a missing or
    unreadable value, never below 0)."""
    return {
        joint.get("name"): tuple(
            max(_number(dynamics.get(key), 0.0), 0.0) for key in ("damping", "friction")
        )
        for joint in _urdf_joints(path)
        if (dynamics := joint.find("dynamics")) is not None
    }


def _urdf_efforts(path: pathlib.Path) -> dict:
    """joint name -> a URDF `<limit effort>` that reads as a number."""
    efforts = {}
    for joint in _urdf_joints(path):
        limit = joint.find("limit")
        effort = _number(limit.get("effort"), math.nan) if limit is not None else math.nan
        if not math.isnan(effort):
            efforts[joint.get("name")] = effort
    return efforts
