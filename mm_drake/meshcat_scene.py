"""The arms in Drake's own viewer: Meshcat recordings that open offline, and a live view.

Geometry, not tied to the paper's pair:
  PlanarArm    a base (x, y) in m, a base angle (rad) and link lengths (m); revolute joints about
               z with relative angles, as in the paper: link k's absolute angle is the base angle
               plus the first k joint angles.
  PlanarTeam   the arms (q is their joints concatenated, arm after arm), the arms whose tips hold
               the object (the force arrows are drawn at the first one's tip) and the links that
               are the held object (drawn in the object's colour).
  paper_team() the paper's pair from mm_drake.parameters: robot 1 (3 links) and robot 2 (2 links),
               whose two last links form the common link, the held object.

ArmScene(team, meshcat) is the drawing Diagram: a MultibodyPlant that is never simulated (links
as boxes, joints as discs, a mount under each base) registered with a SceneGraph, fed q by
MultibodyPositionToGeometryPose and drawn by MeshcatVisualizer. record() replays a logged q into
a Meshcat recording (no re-simulation) with the force (lambda1, lambda2) drawn as an arrow at the
grasp, the desired force as a translucent one, and the desired object path as a line; the view
is planar (Set2dRenderMode, looking down on the x-y plane). The recording plays once and holds
the final pose; the viewer's Animations panel replays it.

  write_recordings(results_dir)   results_dir/figures/trial_NNNN.html for every kept trial's log
                                  (logs/trial_NNNN.npz): one self-contained page (~2.4 MB) that
                                  opens offline in a browser.
  LiveView                        the Meshcat server of `mm-drake run --meshcat`: each finished
                                  trial is replayed there once it is done (see its docstring).
  screenshot(html, png)           a headless Chromium screenshot of a page (software WebGL).
"""

from __future__ import annotations

import dataclasses as dc
import itertools
import math
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
from pydrake.geometry import (
    Box,
    Cylinder,
    Meshcat,
    MeshcatCone,
    MeshcatParams,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    Rgba,
    Role,
    SceneGraph,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame, RevoluteJoint, SpatialInertia
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from . import kinematics
from .parameters import BASE_POSITIONS, LINK_LENGTHS

# ---------------------------------------------------------------- colours and sizes
# The arm colours are matplotlib's tab:blue, tab:orange, ... as in the figures and the GIFs.
ARM_RGBA = (
    (0.122, 0.467, 0.706),
    (1.0, 0.498, 0.055),
    (0.173, 0.627, 0.173),
    (0.839, 0.153, 0.157),
    (0.580, 0.404, 0.741),
    (0.549, 0.337, 0.294),
)
OBJECT_RGBA = (0.35, 0.35, 0.35)
JOINT_RGBA = (0.12, 0.12, 0.12)
MOUNT_RGBA = (0.0, 0.0, 0.0)
FORCE_RGBA = (0.863, 0.078, 0.235)  # crimson: the force lambda
DESIRED_FORCE_RGBA = (0.0, 0.0, 0.0, 0.35)  # the desired force lambda^d, translucent
PATH_RGBA = (0.0, 0.0, 0.0)  # the desired object path

LINK_WIDTH = 0.06  # m, in the plane
OBJECT_WIDTH = 0.09  # m, the held object's links
THICKNESS = 0.04  # m, out of the plane
JOINT_RADIUS = 0.045
FORCE_SCALE = 0.05  # m of arrow per N: lambda1^d's 5 N is a 0.25 m arrow
ARROW_RADIUS = 0.015
HEAD_LENGTH, HEAD_RADIUS = 0.06, 0.035
ARROW_Z = 0.1  # the arrows and the path above the arms (the camera looks down z)
PATH_Z = 0.06
PATH_WIDTH = 0.012  # m
MARGIN = 0.25  # m around everything drawn
FPS = 50.0  # frames per second of the recordings (the logs have 200 samples/s)
PREFIX = "/drake/mm_drake"  # the arrows and the path; the visualizer draws under /drake/arms


def rgba(values) -> Rgba:
    """(r, g, b[, a]) as Meshcat's Rgba (alpha 1 if absent)."""
    return Rgba(*_diffuse(values))


def _diffuse(values) -> np.ndarray:
    """(r, g, b[, a]) as the 4-vector that RegisterVisualGeometry takes (alpha 1 if absent)."""
    r, g, b, *a = values
    return np.array([r, g, b, a[0] if a else 1.0])


# ---------------------------------------------------------------- geometry


class GeometryError(ValueError):
    """A team description that cannot be drawn; the message names the field."""


@dc.dataclass(frozen=True)
class PlanarArm:
    """A planar serial arm: base (x, y) in m, base angle in rad, link lengths in m."""

    base: tuple[float, float]
    link_lengths: tuple[float, ...]
    base_angle: float = 0.0

    def check(self, name: str = "arm") -> PlanarArm:
        base = tuple(self.base)
        if len(base) != 2 or not all(_finite(v) for v in base):
            raise GeometryError(
                f"{name}.base: must be two finite numbers (x, y) in m, got {self.base!r}"
            )
        if not _finite(self.base_angle):
            raise GeometryError(
                f"{name}.base_angle: must be a finite angle in rad, got {self.base_angle!r}"
            )
        if len(self.link_lengths) == 0:
            raise GeometryError(f"{name}.link_lengths: must list at least one link, got []")
        for k, length in enumerate(self.link_lengths):
            if not (_finite(length) and length > 0):
                raise GeometryError(
                    f"{name}.link_lengths[{k}]: must be a positive length in m, got {length!r}"
                )
        return self

    @property
    def num_joints(self) -> int:
        return len(self.link_lengths)

    def joint_positions(self, q) -> np.ndarray:
        """The base, each joint and the tip at the arm's joint angles q, (links + 1, 2)."""
        angles = self.base_angle + np.cumsum(np.asarray(q, float))
        steps = np.c_[np.cos(angles), np.sin(angles)] * np.asarray(self.link_lengths)[:, None]
        return np.vstack([self.base, np.asarray(self.base, float) + np.cumsum(steps, axis=0)])


@dc.dataclass(frozen=True)
class PlanarTeam:
    """Arms whose joints are concatenated in q (arm after arm); `holders`: the arms whose tips
    hold the object (the force is drawn at the first one's tip); `object_links`: the (arm, link)
    pairs, 0-based, that are the held object."""

    arms: tuple[PlanarArm, ...]
    holders: tuple[int, ...] = ()
    object_links: tuple[tuple[int, int], ...] = ()
    # a held object that is a body of its own: (arm, link, x, y, angle, length), a bar of that
    # length (m) centred at (x, y) (m) and turned by angle (rad) in that link's frame
    object_bar: tuple = ()

    def __post_init__(self):
        if len(self.arms) == 0:
            raise GeometryError("arms: a team needs at least one arm, got none")
        for i, arm in enumerate(self.arms):
            if not isinstance(arm, PlanarArm):
                raise GeometryError(f"arms[{i}]: must be a PlanarArm, got {arm!r}")
            arm.check(f"arms[{i}]")
        for k, i in enumerate(self.holders):
            if not (isinstance(i, int) and 0 <= i < len(self.arms)):
                raise GeometryError(
                    f"holders[{k}]: must be an arm index 0..{len(self.arms) - 1}, got {i!r}"
                )
        for k, pair in enumerate(self.object_links):
            ok = (
                len(pair) == 2
                and isinstance(pair[0], int)
                and 0 <= pair[0] < len(self.arms)
                and isinstance(pair[1], int)
                and 0 <= pair[1] < self.arms[pair[0]].num_joints
            )
            if not ok:
                raise GeometryError(
                    f"object_links[{k}]: must be (arm, link) of an existing link, got {pair!r}"
                )

    @property
    def num_positions(self) -> int:
        return sum(arm.num_joints for arm in self.arms)

    def joint_slices(self) -> list[slice]:
        """Where each arm's joints are in q."""
        ends = np.cumsum([0] + [arm.num_joints for arm in self.arms]).tolist()
        return [slice(a, b) for a, b in itertools.pairwise(ends)]

    def joint_positions(self, q) -> list[np.ndarray]:
        """Each arm's base, joints and tip at q (PlanarArm.joint_positions)."""
        q = np.asarray(q, float)
        return [arm.joint_positions(q[s]) for arm, s in zip(self.arms, self.joint_slices())]

    def grasp(self, q) -> np.ndarray | None:
        """Where the force is drawn: the tip of the first holder, None without holders."""
        if not self.holders:
            return None
        i = self.holders[0]
        return self.arms[i].joint_positions(np.asarray(q, float)[self.joint_slices()[i]])[-1]


def _finite(value) -> bool:
    try:
        return math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def paper_team() -> PlanarTeam:
    """Section 6's pair: robot 1 (links 1, 1, 0.5 m) at (0, 0), robot 2 (1, 0.5 m) at (1, 0);
    q = (q11, q12, q13, q21, q22); both tips hold the object, which is the two last links."""
    arms = tuple(
        PlanarArm(tuple(base), tuple(lengths))
        for base, lengths in zip(BASE_POSITIONS, LINK_LENGTHS)
    )
    return PlanarTeam(
        arms,
        holders=(1, 0),
        object_links=tuple((i, arm.num_joints - 1) for i, arm in enumerate(arms)),
    )


def drawing_team(team) -> PlanarTeam:
    """The drawing geometry of a mm_drake.team.Team: the paper's pair, or a planar team whose
    object is a bar through its grasps on the carrying arm's last link; the force is drawn at
    the tip of the arm whose constraint comes first in lambda."""
    from .team import PaperTeam

    if isinstance(team, PaperTeam):
        return paper_team()
    d, k = team.description, team.kinematics
    arms = tuple(
        PlanarArm(
            tuple(a.base), tuple(link.length for link in a.links), math.radians(a.base_angle_deg)
        )
        for a in d.arms
    )
    grasps = d.object.grasps
    xs = [g.position[0] for g in grasps]
    g0 = grasps[0]
    # the bar's centre and axis in the object frame, then in the carrier's last-link frame:
    # link -> tip (l, 0) -> object (grasp 0 inverted)
    centre = ((min(xs) + max(xs)) / 2, float(np.mean([g.position[1] for g in grasps])))
    c, s = math.cos(math.radians(g0.angle_deg)), math.sin(math.radians(g0.angle_deg))
    dx, dy = centre[0] - g0.position[0], centre[1] - g0.position[1]
    x, y = c * dx + s * dy, -s * dx + c * dy
    carrier = int(k.carrier)
    length = arms[carrier].link_lengths[-1]
    bar = (
        carrier,
        len(arms[carrier].link_lengths) - 1,
        length + x,
        y,
        -math.radians(g0.angle_deg),
        max(xs) - min(xs) + 2 * OBJECT_WIDTH,
    )
    return PlanarTeam(arms, holders=(int(k.holders[0]), carrier), object_bar=bar)


def paper_desired_path(q2_desired) -> np.ndarray:
    """The desired object path of the paper's pair: the common tip through the closed chain
    (q = Omega(q2^d), q2^d) at each sample of q2^d (2, n); returns (2, n) in m."""
    q2_desired = np.asarray(q2_desired, float)
    return np.array(
        [kinematics.tip_positions(kinematics.closed_chain_pose(q2))[0] for q2 in q2_desired.T]
    ).T


# ---------------------------------------------------------------- the drawing diagram


def finish_drawing_diagram(scene, builder, scene_graph, plant, name: str) -> None:
    """Completes a drawing Diagram around a finalized `plant` registered with `scene_graph`:
    its input port q feeds MultibodyPositionToGeometryPose, whose poses SceneGraph hands to
    MeshcatVisualizer on scene.meshcat (paths under /drake/arms). Sets scene.visualizer,
    .diagram (named `name`), .context, ._q_port and ._visualizer_context."""
    to_pose = builder.AddSystem(MultibodyPositionToGeometryPose(plant))
    builder.Connect(
        to_pose.get_output_port(), scene_graph.get_source_pose_port(plant.get_source_id())
    )
    scene.visualizer = MeshcatVisualizer.AddToBuilder(
        builder,
        scene_graph,
        scene.meshcat,
        MeshcatVisualizerParams(
            prefix="arms", role=Role.kIllustration, delete_on_initialization_event=False
        ),
    )
    builder.ExportInput(to_pose.get_input_port(), "q")
    scene.diagram = builder.Build()
    scene.diagram.set_name(name)
    scene.context = scene.diagram.CreateDefaultContext()
    scene._q_port = scene.diagram.get_input_port(0)
    scene._visualizer_context = scene.visualizer.GetMyContextFromRoot(scene.context)


class ArmScene:
    """The drawing Diagram of a team on a Meshcat (`self.diagram`, named arm_scene):

    .. pydrake_system::

        name: arm_scene
        input_ports:
        - q

    q (the team's joint angles, rad) feeds MultibodyPositionToGeometryPose, whose poses
    SceneGraph hands to MeshcatVisualizer (paths under /drake/arms). The MultibodyPlant only
    holds the geometry and the joints; it is never simulated. publish(t, q) draws a pose."""

    def __init__(self, team: PlanarTeam, meshcat: Meshcat, draw_links: bool = True):
        self.team, self.meshcat = team, meshcat
        builder = DiagramBuilder()
        self.scene_graph = scene_graph = builder.AddSystem(SceneGraph())
        scene_graph.set_name("scene_graph")
        # the plant is not in the diagram: MultibodyPositionToGeometryPose keeps a reference
        # and this object keeps the plant alive
        self.plant = plant = MultibodyPlant(0.0)
        plant.RegisterAsSourceForSceneGraph(scene_graph)
        self._add_team(plant, draw_links)
        plant.Finalize()
        finish_drawing_diagram(self, builder, scene_graph, plant, "arm_scene")

    def _add_team(self, plant: MultibodyPlant, draw_links: bool) -> None:
        team = self.team
        object_links = set(team.object_links)
        for i, arm in enumerate(team.arms):
            colour = ARM_RGBA[i % len(ARM_RGBA)]
            X_WB = RigidTransform(
                RotationMatrix.MakeZRotation(arm.base_angle), [arm.base[0], arm.base[1], 0.0]
            )
            world = plant.world_body()
            # a mount under the base, in the plane (fixed to the world)
            plant.RegisterVisualGeometry(
                world,
                RigidTransform([arm.base[0], arm.base[1] - 0.06, -0.01]),
                Box(0.2, 0.08, THICKNESS),
                f"arm{i}_mount",
                _diffuse(MOUNT_RGBA),
            )
            parent_frame, X_PJ = world.body_frame(), X_WB
            for k, length in enumerate(arm.link_lengths):
                body = plant.AddRigidBody(
                    f"arm{i}_link{k}",
                    SpatialInertia.SolidBoxWithMass(1.0, length, LINK_WIDTH, THICKNESS),
                )
                frame = plant.AddFrame(
                    FixedOffsetFrame(f"arm{i}_joint{k}_parent", parent_frame, X_PJ)
                )
                plant.AddJoint(
                    RevoluteJoint(f"arm{i}_joint{k}", frame, body.body_frame(), [0.0, 0.0, 1.0])
                )
                held = (i, k) in object_links
                if draw_links:
                    plant.RegisterVisualGeometry(
                        body,
                        RigidTransform([length / 2, 0.0, 0.0]),
                        Box(length, OBJECT_WIDTH if held else LINK_WIDTH, THICKNESS),
                        f"arm{i}_link{k}",
                        _diffuse(OBJECT_RGBA if held else colour),
                    )
                plant.RegisterVisualGeometry(
                    body,
                    RigidTransform(),
                    Cylinder(JOINT_RADIUS, 1.5 * THICKNESS),
                    f"arm{i}_joint{k}",
                    _diffuse(JOINT_RGBA),
                )
                if team.object_bar and team.object_bar[:2] == (i, k):
                    _, _, x, y, angle, bar = team.object_bar
                    plant.RegisterVisualGeometry(
                        body,
                        RigidTransform(RotationMatrix.MakeZRotation(angle), [x, y, 0.0]),
                        Box(bar, OBJECT_WIDTH, THICKNESS),
                        f"arm{i}_object",
                        _diffuse(OBJECT_RGBA),
                    )
                parent_frame, X_PJ = body.body_frame(), RigidTransform([length, 0.0, 0.0])

    def publish(self, t: float, q) -> None:
        """Draws the team at q (at time t of a recording, when Meshcat is recording)."""
        self.context.SetTime(t)
        self._q_port.FixValue(self.context, np.asarray(q, float))
        self.visualizer.ForcedPublish(self._visualizer_context)


# ---------------------------------------------------------------- a recording


@dc.dataclass(frozen=True)
class View:
    """The planar view's bounds (m), as passed to Meshcat.Set2dRenderMode. Meshcat keeps
    xmin, ymin and ymax and sets the right edge by the window's aspect ratio, so a window of
    height H shows the point (x, y) at the pixel ((x - xmin) s, (ymax - y) s), s = H /
    (ymax - ymin)."""

    xmin: float
    xmax: float
    ymin: float
    ymax: float

    def pixel(self, point, height_px: int) -> tuple[float, float]:
        s = height_px / (self.ymax - self.ymin)
        return (point[0] - self.xmin) * s, (self.ymax - point[1]) * s


def view_of(points, margin: float = MARGIN) -> View:
    """Bounds around the points (n, 2), with a margin."""
    points = np.asarray(points, float).reshape(-1, 2)
    low, high = points.min(axis=0) - margin, points.max(axis=0) + margin
    return View(float(low[0]), float(high[0]), float(low[1]), float(high[1]))


def set_view(meshcat: Meshcat, view: View) -> None:
    """Meshcat's 2D mode, an orthographic camera above the x-y plane looking down (-z), x to
    the right and y up (the 2D mode looks down the camera's +y axis, its +z up the screen)."""
    X_WC = RigidTransform(RotationMatrix.MakeXRotation(-np.pi / 2), [0.0, 0.0, 5.0])
    meshcat.Set2dRenderMode(X_WC, view.xmin, view.xmax, view.ymin, view.ymax)


def ribbon(points, width: float, z: float = PATH_Z) -> tuple[np.ndarray, np.ndarray]:
    """A strip of `width` (m) along the planar polyline `points` (2, n), at height z, as the
    vertices (3, 2n) and triangles (3, 2(n-1)) of a triangle mesh: WebGL draws Meshcat's lines
    one pixel wide whatever their line_width."""
    points = np.asarray(points, float)
    keep = np.r_[True, np.hypot(*np.diff(points, axis=1)) > 1e-9]  # no zero-length segments
    points = points[:, keep]
    if points.shape[1] < 2:
        points = np.c_[points, points + [[1e-6], [0.0]]]
    tangent = np.gradient(points, axis=1)
    tangent /= np.hypot(*tangent)
    normal = np.vstack([-tangent[1], tangent[0]]) * (width / 2)
    left, right = points + normal, points - normal
    n = points.shape[1]
    vertices = np.empty((3, 2 * n))
    vertices[:2, 0::2], vertices[:2, 1::2], vertices[2] = left, right, z
    k = np.arange(n - 1)
    faces = np.hstack(
        [np.vstack([2 * k, 2 * k + 1, 2 * k + 2]), np.vstack([2 * k + 1, 2 * k + 3, 2 * k + 2])]
    ).astype(np.int32)
    return np.asfortranarray(vertices), np.asfortranarray(faces)


def add_arrow(meshcat: Meshcat, path: str, colour: Rgba) -> None:
    """An arrow at `path`: a unit shaft and a cone, placed by _set_arrow (or
    spatial_scene.set_arrow) and sized by size_arrow."""
    meshcat.SetObject(f"{path}/shaft", Cylinder(ARROW_RADIUS, 1.0), colour)
    meshcat.SetObject(f"{path}/head", MeshcatCone(HEAD_LENGTH, HEAD_RADIUS, HEAD_RADIUS), colour)


def _set_arrow(
    meshcat: Meshcat, path: str, origin, vector, t: float | None = None, z: float = ARROW_Z
) -> None:
    """The arrow at `path` from `origin` along `vector` (both in the plane, m): its group's
    z axis along the vector, a shaft (a unit cylinder scaled to length) and a cone whose point
    is at the arrow's end (shrunk with arrows shorter than the head)."""
    length = float(np.hypot(*vector))
    angle = math.atan2(vector[1], vector[0]) if length > 0 else 0.0
    R = RotationMatrix.MakeZRotation(angle) @ RotationMatrix.MakeYRotation(np.pi / 2)
    meshcat.SetTransform(path, RigidTransform(R, [origin[0], origin[1], z]), t)
    size_arrow(meshcat, path, length, t)


def size_arrow(meshcat: Meshcat, path: str, length: float, t: float | None = None) -> None:
    """The shaft and cone of the arrow at `path` for `length` (m) along its group's z axis:
    the cone's point at the end, shrunk with arrows shorter than the head."""
    head = min(1.0, length / HEAD_LENGTH) if length > 0 else 1e-4
    shaft = max(length - head * HEAD_LENGTH, 1e-4)
    meshcat.SetTransform(f"{path}/shaft", RigidTransform([0.0, 0.0, shaft / 2]), t)
    meshcat.SetProperty(f"{path}/shaft", "scale", [1.0, 1.0, shaft], t)
    meshcat.SetTransform(
        f"{path}/head", RigidTransform(RotationMatrix.MakeXRotation(np.pi), [0.0, 0.0, length]), t
    )
    meshcat.SetProperty(f"{path}/head", "scale", [head, head, head], t)


@dc.dataclass
class Replay:
    """What a recording draws, sampled at the logged times: q (team's q, n), the force (2, n)
    and desired force (2, n) at the grasp in N, the desired object path (2, m) in m."""

    times: np.ndarray
    q: np.ndarray
    force: np.ndarray | None = None
    desired_force: np.ndarray | None = None
    desired_path: np.ndarray | None = None

    @classmethod
    def from_log(cls, log, team: PlanarTeam, desired_path=None) -> Replay:
        """From a trial log: a mapping with the keys of logs/trial_NNNN.npz (times, state,
        lambda, lambda_desired, q2_desired) or a mm_drake.trials.TrialLog. The desired path is
        the paper's (paper_desired_path of q2_desired) when not given and the team is the
        paper's."""
        get = (
            log.get
            if hasattr(log, "get")
            else lambda name: getattr(log, {"lambda": "lambda_"}.get(name, name), None)
        )
        times, state = get("times"), get("state")
        for name, value in (("times", times), ("state", state)):
            if value is None:
                raise GeometryError(
                    f"log.{name}: missing; a trial log has times, state, "
                    "lambda, lambda_desired and q2_desired"
                )
        times, state = np.asarray(times, float), np.asarray(state, float)
        n = team.num_positions
        if state.ndim != 2 or state.shape[0] < n or state.shape[1] != times.shape[0]:
            raise GeometryError(
                f"log.state: must be ({n} positions [+ velocities], "
                f"{times.shape[0]} samples), got shape {state.shape}"
            )
        force, desired = (get(name) for name in ("lambda", "lambda_desired"))
        q2_desired = get("q2_desired")
        if desired_path is None and q2_desired is not None and team == paper_team():
            desired_path = paper_desired_path(q2_desired)
        return cls(
            times,
            state[:n],
            None if force is None else np.asarray(force, float)[:2],
            None if desired is None else np.asarray(desired, float)[:2],
            None if desired_path is None else np.asarray(desired_path, float),
        )

    def sample_period(self) -> float:
        """The logs' sample period, s (1 s for a single sample)."""
        return float(np.median(np.diff(self.times))) if len(self.times) > 1 else 1.0

    def stride(self, fps: float = FPS) -> int:
        """Samples per frame of a recording at about `fps` frames per second."""
        return max(1, round(1.0 / (fps * self.sample_period())))

    def frames(self, fps: float = FPS) -> np.ndarray:
        """Indices of the samples drawn: every stride-th and the last one."""
        index = np.arange(0, len(self.times), self.stride(fps))
        last = len(self.times) - 1
        return index if index[-1] == last else np.append(index, last)

    def view(self, team: PlanarTeam) -> View:
        """Bounds around every pose drawn, the mounts, the arrows' ends and the path."""
        points = [np.vstack(team.joint_positions(q)) for q in self.q.T[self.frames()]]
        points.append(np.array([(arm.base[0], arm.base[1] - 0.1) for arm in team.arms]))
        if self.desired_path is not None:
            points.append(self.desired_path.T)
        for force in (self.force, self.desired_force):
            if force is not None and team.holders:
                grasps = np.array([team.grasp(q) for q in self.q.T[self.frames()]])
                points.append(grasps + FORCE_SCALE * force.T[self.frames()])
        return view_of(np.vstack(points))


def record(scene: ArmScene, replay: Replay, fps: float = FPS, set_camera: bool = True) -> View:
    """Replays `replay` on the scene's Meshcat as its recording (replacing any earlier one) and
    (with set_camera) sets the planar view; returns the view. The scene shows the first pose
    before the recording plays and the last once it has played."""
    meshcat, team = scene.meshcat, scene.team
    frames = replay.frames(fps)
    rate = 1.0 / (replay.stride(fps) * replay.sample_period())  # plays in real time
    arrows = []
    if team.holders:
        if replay.desired_force is not None:
            arrows.append(
                (
                    f"{PREFIX}/desired_force",
                    replay.desired_force,
                    rgba(DESIRED_FORCE_RGBA),
                    ARROW_Z - 0.02,
                )
            )
        if replay.force is not None:
            arrows.append((f"{PREFIX}/force", replay.force, rgba(FORCE_RGBA), ARROW_Z))
    for path, _, colour, _ in arrows:
        add_arrow(meshcat, path, colour)
    if replay.desired_path is not None:
        vertices, faces = ribbon(replay.desired_path, PATH_WIDTH)
        meshcat.SetTriangleMesh(f"{PREFIX}/desired_path", vertices, faces, rgba(PATH_RGBA))

    def draw(index, t):
        q = replay.q[:, index]
        scene.publish(t, q)
        grasp = team.grasp(q)
        for path, force, _, z in arrows:
            _set_arrow(meshcat, path, grasp, FORCE_SCALE * force[:, index], t, z)

    meshcat.DeleteRecording()
    draw(frames[0], 0.0)  # the pose before the recording plays
    meshcat.StartRecording(rate, set_visualizations_while_recording=False)
    for frame, index in enumerate(frames):
        draw(index, (frame + 0.5) / rate)  # mid-frame: the frame number floors to `frame`
    meshcat.StopRecording()
    meshcat.PublishRecording()
    view = replay.view(team)
    if set_camera:
        set_view(meshcat, view)
    return view


def offline_meshcat() -> Meshcat:
    """A Meshcat that only builds a recording's page: on an ephemeral port (7000.. stay free for
    live views), without its "listening for connections" line (nobody connects)."""
    import logging

    from pydrake.common import configure_logging  # noqa: F401  (sets up drake's logger)

    logger = logging.getLogger("drake")
    level = logger.level
    logger.setLevel(max(level, logging.WARNING))
    try:
        return Meshcat(MeshcatParams(host="localhost", port=0, show_stats_plot=False))
    finally:
        logger.setLevel(level)


def recording_html(
    replay: Replay, team: PlanarTeam | None = None, draw_links: bool = True
) -> tuple[str, View]:
    """One self-contained HTML page of the recording, and its view."""
    team = team if team is not None else paper_team()
    meshcat = offline_meshcat()
    scene = ArmScene(team, meshcat, draw_links=draw_links)
    view = record(scene, replay)
    return meshcat.StaticHtml(), view


def recording_path(results_dir, trial: int) -> pathlib.Path:
    return pathlib.Path(results_dir) / "figures" / f"trial_{trial:04d}.html"


def logged_trials(results_dir) -> dict[int, pathlib.Path]:
    """The kept trials' logs: {trial: results_dir/logs/trial_NNNN.npz}."""
    found = {}
    for path in sorted((pathlib.Path(results_dir) / "logs").glob("trial_*.npz")):
        if match := re.fullmatch(r"trial_(\d+)\.npz", path.name):
            found[int(match.group(1))] = path
    return found


def write_recording(
    results_dir, trial: int, team: PlanarTeam | None = None, desired_path=None
) -> pathlib.Path:
    """results_dir/figures/trial_NNNN.html from logs/trial_NNNN.npz; returns its path.
    desired_path: a function of the log's times giving the desired object path (2, samples)
    (default: the paper's pair's)."""
    log_path = pathlib.Path(results_dir) / "logs" / f"trial_{trial:04d}.npz"
    if not log_path.exists():
        raise FileNotFoundError(
            f"{log_path}: no log of trial {trial} (only kept trials have "
            "one: keep_logs and the last)"
        )
    team = team if team is not None else paper_team()
    with np.load(log_path) as data:
        log = {name: data[name] for name in data.files}
    try:
        path_points = (
            desired_path(log["times"]) if desired_path is not None and "times" in log else None
        )
        replay = Replay.from_log(log, team, path_points)
    except GeometryError as error:
        from .results import ResultsError

        raise ResultsError(f"{log_path}: {error}") from None
    html, _ = recording_html(replay, team)
    path = recording_path(results_dir, trial)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(path.name + ".partial")
    temporary.write_text(html)
    temporary.replace(path)
    return path


def write_recordings(
    results_dir, trials=None, team: PlanarTeam | None = None, desired_path=None
) -> list[pathlib.Path]:
    """A recording for each kept trial (default: every log in results_dir/logs); returns the
    paths written."""
    logs = logged_trials(results_dir)
    trials = sorted(logs) if trials is None else list(trials)
    return [write_recording(results_dir, trial, team, desired_path) for trial in trials]


# ---------------------------------------------------------------- the live view


class LiveView:
    """`mm-drake run --meshcat`: a Meshcat server on this machine (localhost, the first free
    port from 7000) for the run. `offer(trial, log)` after each finished trial replays it there
    as a recording, in real time; while one is still playing, the trials that finish are not
    drawn (a 2 s trial simulates in ~0.16 s and a replay costs ~27 ms: drawing every trial would
    slow the run by ~17 %, one per 2 s of replay costs ~1 %); `finish()` draws the last trial
    offered if it was skipped. Nothing is added to the simulated diagram, so the trials run as
    fast as without the view. The view lives as long as the process (`wait()`).

    `team`: the planar drawing geometry (default: the paper's pair; `drawing_team` of any
    planar team); `desired_path`: a function of a log's times giving the desired object path,
    (2 or 3, samples), computed once per trial length. A spatial team's view is
    mm_drake.spatial_scene.SpatialLiveView."""

    spatial = None  # the spatial team drawn (SpatialLiveView: its team)

    def __init__(
        self,
        team: PlanarTeam | None = None,
        port: int | None = None,
        clock=time.monotonic,
        desired_path=None,
    ):
        from .config import ConfigError

        self.team = team if team is not None else paper_team()
        self._desired_path, self._paths = desired_path, {}
        try:
            self.meshcat = Meshcat(
                MeshcatParams(host="localhost", port=port, show_stats_plot=False)
            )
        except RuntimeError as error:
            raise ConfigError(f"--meshcat: could not start a Meshcat server: {error}") from None
        self.scene = self._make_scene()
        self._clock = clock
        self._free_at = -math.inf
        self._pending = None
        self.shown: list[int] = []

    @property
    def url(self) -> str:
        return self.meshcat.web_url()

    def offer(self, trial: int, log) -> bool:
        """Replays the trial unless the previous replay is still playing; True if drawn."""
        if self._clock() < self._free_at:
            self._pending = (trial, log)
            return False
        self.show(trial, log)
        return True

    def _make_scene(self):
        return ArmScene(self.team, self.meshcat)

    def _draw(self, log, desired_path) -> None:
        replay = Replay.from_log(log, self.team, desired_path)
        record(self.scene, replay, set_camera=not self.shown)  # a viewer's zoom is kept

    def show(self, trial: int, log) -> None:
        times = np.asarray(log["times"] if hasattr(log, "get") else log.times, float)
        self._draw(log, self._desired(times))
        self._pending = None
        self.shown.append(trial)
        self._free_at = self._clock() + float(times[-1] - times[0])

    def _desired(self, times):
        """The desired object path at `times` (the same for every trial of a run: kept)."""
        if self._desired_path is None:
            return None
        key = (len(times), float(times[0]), float(times[-1]))
        if key not in self._paths:
            self._paths[key] = np.asarray(self._desired_path(times), float)
        return self._paths[key]

    def finish(self) -> None:
        """Draws the last trial offered if it was skipped."""
        if self._pending is not None:
            self.show(*self._pending)

    def wait(self) -> None:
        """On a terminal, keeps the view open until Enter (the server ends with the process);
        returns at once otherwise (a script, CI)."""
        if not sys.stdin.isatty():
            return
        try:
            input(
                f"mm-drake: the live view at {self.url} closes with this command; press "
                "Enter to end it "
            )
        except (EOFError, KeyboardInterrupt):
            print()


# ---------------------------------------------------------------- a browser

BROWSERS = ("chromium-headless-shell", "chromium", "chromium-browser", "google-chrome")


def find_browser() -> str | None:
    """A headless Chromium on PATH (Debian's chromium-headless-shell first), or None."""
    for name in BROWSERS:
        if path := shutil.which(name):
            return path
    return None


def screenshot(
    page, png, size=(1000, 800), budget_ms: int = 10000, browser=None, timeout_s: float = 120.0
) -> pathlib.Path:
    """A PNG of the page (a file or a URL) as headless Chromium renders it, WebGL in software
    (SwiftShader), after `budget_ms` of the page's virtual time (a recording has played)."""
    browser = browser or find_browser()
    if browser is None:
        raise FileNotFoundError(
            "no headless Chromium on PATH (Debian's "
            "chromium-headless-shell; scripts/setup.sh installs it)"
        )
    page = str(page)
    url = page if re.match(r"^[a-z]+://", page) else pathlib.Path(page).resolve().as_uri()
    png = pathlib.Path(png).resolve()
    headless = [] if pathlib.Path(browser).name == "chromium-headless-shell" else ["--headless"]
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run(
            [
                browser,
                *headless,
                "--no-sandbox",
                "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader",
                "--hide-scrollbars",
                f"--user-data-dir={profile}",
                f"--window-size={size[0]},{size[1]}",
                f"--virtual-time-budget={budget_ms}",
                f"--screenshot={png}",
                url,
            ],
            check=True,
            capture_output=True,
            timeout=timeout_s,
        )
    if not png.exists():
        raise RuntimeError(f"{browser} wrote no screenshot of {url}")
    return png
