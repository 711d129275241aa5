"""The arms in Drake's own viewer: Meshcat recordings that open offline, and a live view, for
any team (mm_drake.teams.base.Team), in 2D or 3D as the team's `dimension` says.

Scene(team, meshcat) is the drawing Diagram: a MultibodyPlant that is never simulated,
registered with a SceneGraph, fed q by MultibodyPositionToGeometryPose and drawn by
MeshcatVisualizer. Its geometry comes from the team (Team.scene_model): a planar team's
PlanarGeometry (links as boxes, joints as discs, a mount under each base; the view looks down
on the x-y plane, Set2dRenderMode), or a spatial team's model files with their own visual
geometry (mm_drake.viewer.spatial_scene; a floor, a perspective camera). record() replays a logged q
into a Meshcat recording (no re-simulation) with the force lambda on the first holding arm
drawn as an arrow at its grasp (Team.grasp_point), the desired force as a translucent one, and
the desired object path as a line. The recording plays once and holds the final pose; the
viewer's Animations panel replays it.

  write_recordings(results_dir, team)   results_dir/figures/trial_NNNN.html for every kept
                                        trial's log (logs/trial_NNNN.npz, read through
                                        mm_drake.experiment.results): one self-contained page (~2.4
                                        MB)
                                        that opens offline in a browser.
  LiveView(team)                        the Meshcat server of `mm-drake run --meshcat`: each
                                        finished trial is replayed there once it is done.
                                        WebGL); it serves the tests and the benchmark.
"""

from __future__ import annotations

import dataclasses as dc
import gc
import math
import pathlib
import sys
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

from ..experiment import results
from ..experiment.trial_runner import TrialLog
from ..teams.base import OBJECT_WIDTH, Team
from ..teams.planar import PAPER_TEAM
from . import spatial_scene
from .page_compression import packed_page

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


# ---------------------------------------------------------------- the drawing diagram


class GeometryError(ValueError):
    """A log that cannot be drawn; the message names the field."""


class Scene:
    """The drawing Diagram of a team on a Meshcat (`self.diagram`, named arm_scene in 2D,
    spatial_scene in 3D):

    .. pydrake_system::

        name: arm_scene
        input_ports:
        - q

    q (the team's joint angles, rad) feeds MultibodyPositionToGeometryPose, whose poses
    SceneGraph hands to MeshcatVisualizer (paths under /drake/arms). The MultibodyPlant only
    holds the geometry and the joints (the team's Team.scene_model); it is never simulated.
    publish(t, q) draws a pose. draw_links=False leaves a planar team's links out (the browser
    test's control)."""

    def __init__(self, team: Team, meshcat: Meshcat, draw_links: bool = True):
        self.team, self.meshcat = team, meshcat
        builder = DiagramBuilder()
        self.scene_graph = scene_graph = builder.AddSystem(SceneGraph())
        scene_graph.set_name("scene_graph")
        # the plant is not in the diagram: MultibodyPositionToGeometryPose keeps a reference
        # and this object keeps the plant alive
        if team.dimension == 3:
            self.model = spatial_scene.drawing_model(team, scene_graph)
            self.plant = self.model.plant
            self._plant_order = np.argsort(self.model.q_index)
            name = "spatial_scene"
        else:
            self.plant = plant = MultibodyPlant(0.0)
            plant.RegisterAsSourceForSceneGraph(scene_graph)
            add_planar_geometry(plant, team.scene_model(), draw_links)
            plant.Finalize()
            self._plant_order = None
            name = "arm_scene"
        self._finish(builder, name)
        if team.dimension == 3:
            floor = rgba(spatial_scene.FLOOR_RGBA)
            meshcat.SetObject(f"{PREFIX}/floor", Box(3.0, 2.0, 0.01), floor)
            meshcat.SetTransform(f"{PREFIX}/floor", RigidTransform([0.0, 0.0, -0.005]))
            for path in ("/Grid", "/Axes"):
                meshcat.SetProperty(path, "visible", False)

    def _finish(self, builder, name: str) -> None:
        """Its input port q feeds MultibodyPositionToGeometryPose, whose poses SceneGraph hands
        to MeshcatVisualizer on self.meshcat (paths under /drake/arms)."""
        plant, scene_graph = self.plant, self.scene_graph
        to_pose = builder.AddSystem(MultibodyPositionToGeometryPose(plant))
        builder.Connect(
            to_pose.get_output_port(), scene_graph.get_source_pose_port(plant.get_source_id())
        )
        self.visualizer = MeshcatVisualizer.AddToBuilder(
            builder,
            scene_graph,
            self.meshcat,
            MeshcatVisualizerParams(
                prefix="arms", role=Role.kIllustration, delete_on_initialization_event=False
            ),
        )
        builder.ExportInput(to_pose.get_input_port(), "q")
        self.diagram = builder.Build()
        self.diagram.set_name(name)
        self.context = self.diagram.CreateDefaultContext()
        self._q_port = self.diagram.get_input_port(0)
        self._visualizer_context = self.visualizer.GetMyContextFromRoot(self.context)

    def publish(self, t: float, q) -> None:
        """Draws the team at q (team order; at time t of a recording, when Meshcat is
        recording)."""
        q = np.asarray(q, float)
        self.context.SetTime(t)
        order = self._plant_order
        self._q_port.FixValue(self.context, q if order is None else q[order])
        self.visualizer.ForcedPublish(self._visualizer_context)


def add_planar_geometry(plant: MultibodyPlant, geometry, draw_links: bool = True) -> None:
    """A planar team's arms (team_base.PlanarGeometry) in `plant`: revolute joints about z, a
    box per link (the held object's links in its colour), a disc per joint, a mount under
    each base and the object's bar."""
    object_links = set(geometry.object_links)
    for i, ((bx, by, base_angle), lengths) in enumerate(zip(geometry.bases, geometry.lengths)):
        colour = ARM_RGBA[i % len(ARM_RGBA)]
        X_WB = RigidTransform(RotationMatrix.MakeZRotation(base_angle), [bx, by, 0.0])
        world = plant.world_body()
        # a mount under the base, in the plane (fixed to the world)
        plant.RegisterVisualGeometry(
            world,
            RigidTransform([bx, by - 0.06, -0.01]),
            Box(0.2, 0.08, THICKNESS),
            f"arm{i}_mount",
            _diffuse(MOUNT_RGBA),
        )
        parent_frame, X_PJ = world.body_frame(), X_WB
        for k, length in enumerate(lengths):
            body = plant.AddRigidBody(
                f"arm{i}_link{k}",
                SpatialInertia.SolidBoxWithMass(1.0, length, LINK_WIDTH, THICKNESS),
            )
            frame = plant.AddFrame(FixedOffsetFrame(f"arm{i}_joint{k}_parent", parent_frame, X_PJ))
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
            if geometry.object_bar and tuple(geometry.object_bar[:2]) == (i, k):
                _, _, x, y, angle, bar = geometry.object_bar
                plant.RegisterVisualGeometry(
                    body,
                    RigidTransform(RotationMatrix.MakeZRotation(angle), [x, y, 0.0]),
                    Box(bar, OBJECT_WIDTH, THICKNESS),
                    f"arm{i}_object",
                    _diffuse(OBJECT_RGBA),
                )
            parent_frame, X_PJ = body.body_frame(), RigidTransform([length, 0.0, 0.0])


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
    """What a recording draws, sampled at the logged times: q (team's q, n), the force on the
    first holding arm and its desired value (dimension, samples) in N, the desired object path
    (dimension, m) in m."""

    times: np.ndarray
    q: np.ndarray
    force: np.ndarray | None = None
    desired_force: np.ndarray | None = None
    desired_path: np.ndarray | None = None

    @classmethod
    def from_log(cls, log, team: Team, desired_path=None) -> Replay:
        """From a trial log: a mapping with the keys of logs/trial_NNNN.npz (times, state,
        lambda, lambda_desired, q2_desired; TrialLog.arrays). The desired path is the team's
        object point along Q(0, q2_desired) when not given and the log has q2_desired.
        GeometryError naming what is missing or misshapen."""
        for name in ("times", "state"):
            if name not in log:
                raise GeometryError(
                    f"log.{name}: missing; a trial log has times, state, "
                    "lambda, lambda_desired and q2_desired"
                )
        times, state = np.asarray(log["times"], float), np.asarray(log["state"], float)
        n = team.sizes.joints
        if state.ndim != 2 or state.shape[0] < n or state.shape[1] != times.shape[0]:
            raise GeometryError(
                f"log.state: must be ({n} positions [+ velocities], "
                f"{times.shape[0]} samples), got shape {state.shape}"
            )
        force, desired = (log.get(name) for name in ("lambda", "lambda_desired"))
        if desired_path is None and "q2_desired" in log:
            poses = team.poses_along(np.asarray(log["q2_desired"], float).T)
            desired_path = np.array([team.object_point(q) for q in poses]).T
        d = team.dimension
        return cls(
            times,
            state[:n],
            None if force is None else np.asarray(force, float)[:d],
            None if desired is None else np.asarray(desired, float)[:d],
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

    def view(self, team: Team) -> View:
        """A planar team's view: bounds around every pose drawn, the mounts, the arrows' ends
        and the path."""
        frames = self.q.T[self.frames()]
        points = [np.vstack(team.arm_points(q)) for q in frames]
        points.append(np.array([(x, y - 0.1) for x, y, _ in team.scene_model().bases]))
        if self.desired_path is not None:
            points.append(self.desired_path.T)
        for force in (self.force, self.desired_force):
            if force is not None:
                grasps = np.array([team.grasp_point(q) for q in frames])
                points.append(grasps + FORCE_SCALE * force.T[self.frames()])
        return view_of(np.vstack(points))


def record(scene: Scene, replay: Replay, fps: float = FPS, set_camera: bool = True):
    """Replays `replay` on the scene's Meshcat as its recording (replacing any earlier one) and
    (with set_camera) sets the view: a planar team's from above (returned), a spatial team's
    perspective camera (None returned). The scene shows the first pose before the recording
    plays and the last once it has played."""
    meshcat, team = scene.meshcat, scene.team
    planar = team.dimension == 2
    frames = replay.frames(fps)
    rate = 1.0 / (replay.stride(fps) * replay.sample_period())  # plays in real time
    arrows = []
    if replay.desired_force is not None:
        arrows.append(
            (f"{PREFIX}/desired_force", replay.desired_force, rgba(DESIRED_FORCE_RGBA), -0.02)
        )
    if replay.force is not None:
        arrows.append((f"{PREFIX}/force", replay.force, rgba(FORCE_RGBA), 0.0))
    for path, _, colour, _ in arrows:
        add_arrow(meshcat, path, colour)
    if replay.desired_path is not None and planar:
        vertices, faces = ribbon(replay.desired_path, PATH_WIDTH)
        meshcat.SetTriangleMesh(f"{PREFIX}/desired_path", vertices, faces, rgba(PATH_RGBA))
    elif replay.desired_path is not None:
        meshcat.SetLine(f"{PREFIX}/desired_path", replay.desired_path, 3.0, rgba(PATH_RGBA))

    def draw(index, t):
        q = replay.q[:, index]
        scene.publish(t, q)
        grasp = team.grasp_point(q)
        for path, force, _, dz in arrows:
            if planar:
                _set_arrow(meshcat, path, grasp, FORCE_SCALE * force[:, index], t, ARROW_Z + dz)
            else:
                set_arrow(meshcat, path, grasp, spatial_scene.FORCE_SCALE * force[:, index], t)

    meshcat.DeleteRecording()
    draw(frames[0], 0.0)  # the pose before the recording plays
    meshcat.StartRecording(rate, set_visualizations_while_recording=False)
    for frame, index in enumerate(frames):
        draw(index, (frame + 0.5) / rate)  # mid-frame: the frame number floors to `frame`
    meshcat.StopRecording()
    meshcat.PublishRecording()
    if not planar:
        if set_camera:  # the live view sets it once: a viewer's own camera is kept
            meshcat.SetCameraPose(*spatial_scene.CAMERA)
        return None
    view = replay.view(team)
    if set_camera:
        set_view(meshcat, view)
    return view


def set_arrow(meshcat: Meshcat, path: str, origin, vector, t: float | None = None) -> None:
    """The arrow at `path` (add_arrow) from `origin` along `vector` (m, 3D)."""
    vector = np.asarray(vector, float)
    length = float(np.linalg.norm(vector))
    R = RotationMatrix.MakeFromOneVector(vector / length, 2) if length > 1e-9 else RotationMatrix()
    meshcat.SetTransform(path, RigidTransform(R, np.asarray(origin, float)), t)
    size_arrow(meshcat, path, length, t)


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


def recording_html(replay: Replay, team: Team | None = None, draw_links: bool = True):
    """One self-contained HTML page of the recording, and its view (None in 3D)."""
    team = team if team is not None else PAPER_TEAM
    meshcat = offline_meshcat()
    scene = Scene(team, meshcat, draw_links=draw_links)
    view = record(scene, replay)
    html = meshcat.StaticHtml()
    del scene, meshcat
    free_meshcats()
    return html, view


def free_meshcats() -> None:
    """Frees unreachable Meshcats now, on this thread. A Drake Meshcat must be freed on the
    thread that made it (elsewhere its destructor aborts the process: meshcat.cc, ~Impl); a
    scene's Meshcat sits in reference cycles (the drawing diagram's systems), which any
    thread's garbage collection may free, e.g. one run by a Dask cluster's thread in the same
    process. So whoever drops one collects at once."""
    gc.collect()


def recording_path(results_dir, trial: int) -> pathlib.Path:
    return pathlib.Path(results_dir) / "figures" / f"trial_{trial:04d}.html"


def write_recording(
    results_dir,
    trial: int,
    team: Team | None = None,
    desired_path=None,
    log_path=None,
    caption: str = "",
) -> pathlib.Path:
    """results_dir/figures/trial_NNNN.html from logs/trial_NNNN.npz (read by
    results.read_log); returns its path. desired_path: a function of the log's times giving
    the desired object path (dimension, samples) (default: the team's object point along
    q2_desired); team: default the paper's pair; caption: a line shown over the scene (a task
    family's trial: which task it ran), escaped as text."""
    team = team if team is not None else PAPER_TEAM
    if log_path is None:
        log_path = results.kept_logs(results_dir).get(trial)
    if log_path is None:
        raise FileNotFoundError(
            f"{pathlib.Path(results_dir) / 'logs' / f'trial_{trial:04d}.npz'}: no log of trial "
            f"{trial} (only kept trials have one: keep_logs and the last)"
        )
    log = results.read_log(log_path)
    try:
        # checked before a Meshcat exists: an error's traceback would hold it past this call,
        # and a Meshcat freed by the garbage collector on another thread aborts the process
        replay = Replay.from_log(
            log, team, desired_path(log["times"]) if desired_path is not None else None
        )
    except GeometryError as error:
        raise results.ResultsError(f"{log_path}: {error}") from None
    html, _ = recording_html(replay, team)
    if caption:
        import html as html_text

        banner = (
            "<div id='mm-drake-caption' style='position:fixed;top:4px;left:8px;z-index:10;"
            "font:13px sans-serif;background:rgba(255,255,255,0.8);padding:2px 6px'>"
            f"{html_text.escape(caption)}</div>"
        )
        html = html.replace("<body>", "<body>" + banner, 1)
    path = recording_path(results_dir, trial)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(path.name + ".partial")
    temporary.write_text(packed_page(html))  # mesh robots' pages packed (<= 10 MB)
    temporary.replace(path)
    return path


def write_recordings(
    results_dir, team: Team | None = None, desired_path=None, trials=None, captions=None
) -> list[pathlib.Path]:
    """A recording for each kept trial (default: every log in results_dir/logs); returns the
    paths written. captions: trial -> the line its page shows (write_recording)."""
    logs = results.kept_logs(results_dir)
    trials = sorted(logs) if trials is None else list(trials)
    captions = captions or {}
    return [
        write_recording(
            results_dir, trial, team, desired_path, logs.get(trial), captions.get(trial, "")
        )
        for trial in trials
    ]


# ---------------------------------------------------------------- the live view


class LiveView:
    """`mm-drake run --meshcat`: a Meshcat server on this machine (localhost, the first free
    port from 7000) for the run. `offer(trial, log)` after each finished trial replays it there
    as a recording, in real time; while one is still playing, the trials that finish are not
    drawn (a 2 s trial simulates in ~0.16 s and a replay costs ~27 ms: drawing every trial would
    slow the run by ~17 %, one per 2 s of replay costs ~1 %); `finish()` draws the last trial
    offered if it was skipped. Nothing is added to the simulated diagram, so the trials run as
    fast as without the view. The view lives as long as the process (`wait()`).

    `team`: the team drawn, in 2D or 3D (default: the paper's pair); `desired_path`: a
    function of a log's times giving the desired object path, (dimension, samples), computed
    once per trial length. A log is a TrialLog or the arrays of logs/trial_NNNN.npz."""

    def __init__(
        self,
        team: Team | None = None,
        port: int | None = None,
        clock=time.monotonic,
        desired_path=None,
    ):
        from ..config.schema import ConfigError

        self.team = team if team is not None else PAPER_TEAM
        self._desired_path, self._paths = desired_path, {}
        try:
            self.meshcat = Meshcat(
                MeshcatParams(host="localhost", port=port, show_stats_plot=False)
            )
        except RuntimeError as error:
            raise ConfigError(f"--meshcat: could not start a Meshcat server: {error}") from None
        self.scene = Scene(self.team, self.meshcat)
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

    def show(self, trial: int, log) -> None:
        arrays = log.arrays() if isinstance(log, TrialLog) else log
        times = np.asarray(arrays["times"], float)
        replay = Replay.from_log(arrays, self.team, self._desired(times))
        record(self.scene, replay, set_camera=not self.shown)  # a viewer's zoom is kept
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

    def close(self) -> None:
        """Ends the server now, on this thread (see free_meshcats); the view cannot be used
        after."""
        self.scene = self.meshcat = self._pending = None
        free_meshcats()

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
