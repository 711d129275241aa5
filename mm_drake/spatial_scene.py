"""Meshcat recordings of a spatial team (mm_drake.spatial): the arms as their model files draw
them, the held box, the force on the holding arm's grasp and the desired box path, in 3D.

SpatialScene(team, meshcat) is the drawing Diagram: a second MultibodyPlant built from the same
description with its visual geometry (mm_drake.spatial.build_model with a SceneGraph; never
simulated), fed the team's q by MultibodyPositionToGeometryPose and drawn by MeshcatVisualizer.
record() replays a logged trial into a Meshcat recording (no re-simulation): the force lambda_p
(N, world frame) that the box applies to the first holding arm drawn as an arrow at that arm's
grasp frame, the desired force as a translucent arrow, the desired path of the box's origin as a
line, and a floor.

  write_recordings(results_dir, team)   results_dir/figures/trial_NNNN.html for every kept
                                        trial's log: one self-contained page that opens offline.
"""

from __future__ import annotations

import pathlib

import numpy as np
from pydrake.geometry import (
    Box,
    Meshcat,
    Rgba,
    SceneGraph,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import DiagramBuilder

from .meshcat_scene import (
    DESIRED_FORCE_RGBA,
    FORCE_RGBA,
    FPS,
    PATH_RGBA,
    PREFIX,
    GeometryError,
    LiveView,
    add_arrow,
    finish_drawing_diagram,
    logged_trials,
    offline_meshcat,
    recording_path,
    rgba,
    size_arrow,
)
from .page_compression import packed_page
from .spatial import build_model

FORCE_SCALE = 0.02  # m of arrow per N: a 10 N squeeze is a 0.2 m arrow
FLOOR_RGBA = (0.85, 0.85, 0.82, 1.0)
CAMERA = ((1.2, -2.0, 1.1), (0.0, 0.0, 0.35))  # where the camera is and what it looks at, m


class SpatialScene:
    """The drawing Diagram of a spatial team on a Meshcat (`self.diagram`, named
    spatial_scene):

    .. pydrake_system::

        name: spatial_scene
        input_ports:
        - q

    q (the plant's positions: the team's joints in the plant's order) feeds
    MultibodyPositionToGeometryPose, whose poses SceneGraph hands to MeshcatVisualizer (paths
    under /drake/arms). publish(t, q) draws the team at its q (team order)."""

    def __init__(self, team, meshcat: Meshcat):
        self.team, self.meshcat = team, meshcat
        builder = DiagramBuilder()
        scene_graph = builder.AddSystem(SceneGraph())
        scene_graph.set_name("scene_graph")
        # the plant is not in the diagram: MultibodyPositionToGeometryPose keeps a reference
        # and this object keeps the plant alive
        self.model = build_model(team.description, scene_graph=scene_graph)
        finish_drawing_diagram(self, builder, scene_graph, self.model.plant, "spatial_scene")
        self._plant_order = np.argsort(self.model.q_index)
        meshcat.SetObject(f"{PREFIX}/floor", Box(3.0, 2.0, 0.01), Rgba(*FLOOR_RGBA))
        meshcat.SetTransform(f"{PREFIX}/floor", RigidTransform([0.0, 0.0, -0.005]))
        for path in ("/Grid", "/Axes"):
            meshcat.SetProperty(path, "visible", False)

    def publish(self, t: float, q) -> None:
        self.context.SetTime(t)
        self._q_port.FixValue(self.context, np.asarray(q, float)[self._plant_order])
        self.visualizer.ForcedPublish(self._visualizer_context)


def set_arrow(meshcat: Meshcat, path: str, origin, vector, t: float | None = None) -> None:
    """The arrow at `path` (meshcat_scene.add_arrow) from `origin` along `vector` (m, 3D)."""
    vector = np.asarray(vector, float)
    length = float(np.linalg.norm(vector))
    R = RotationMatrix.MakeFromOneVector(vector / length, 2) if length > 1e-9 else RotationMatrix()
    meshcat.SetTransform(path, RigidTransform(R, np.asarray(origin, float)), t)
    size_arrow(meshcat, path, length, t)


def check_log(team, log) -> tuple[np.ndarray, np.ndarray]:
    """(times, state) of a trial log; GeometryError naming what is missing or misshapen."""
    for name in ("times", "state"):
        if name not in log:
            raise GeometryError(
                f"log.{name}: missing; a trial log has times, state, lambda and lambda_desired"
            )
    times, state = np.asarray(log["times"], float), np.asarray(log["state"], float)
    n = team.sizes.joints
    if state.ndim != 2 or state.shape[0] < n or state.shape[1] != times.shape[0]:
        raise GeometryError(
            f"log.state: must be ({n} positions [+ velocities], "
            f"{times.shape[0]} samples), got shape {state.shape}"
        )
    return times, state


def record(
    scene: SpatialScene, log, desired_path=None, fps: float = FPS, set_camera: bool = True
) -> None:
    """Replays a trial log (the arrays of logs/trial_NNNN.npz: times, state, lambda,
    lambda_desired) on the scene's Meshcat as its recording; desired_path (3, samples): the
    desired path of the box's origin."""
    meshcat, team = scene.meshcat, scene.team
    times, state = check_log(team, log)
    n = team.sizes.joints
    period = float(np.median(np.diff(times))) if len(times) > 1 else 1.0
    stride = max(1, round(1.0 / (fps * period)))
    frames = np.arange(0, len(times), stride)
    if frames[-1] != len(times) - 1:
        frames = np.append(frames, len(times) - 1)
    rate = 1.0 / (stride * period)
    holder = team.model.arms[team.model.holders[0]].grasp
    arrows = [
        (f"{PREFIX}/{name}", np.asarray(log[key], float)[:3], rgba(values))
        for name, key, values in (
            ("desired_force", "lambda_desired", DESIRED_FORCE_RGBA),
            ("force", "lambda", FORCE_RGBA),
        )
        if key in log
    ]
    for path, _, colour in arrows:
        add_arrow(meshcat, path, colour)
    if desired_path is not None:
        meshcat.SetLine(
            f"{PREFIX}/desired_path", np.asarray(desired_path, float), 3.0, rgba(PATH_RGBA)
        )
    context = team.model.plant.CreateDefaultContext()
    order = np.argsort(team.model.q_index)

    def draw(index, t):
        q = state[:n, index]
        scene.publish(t, q)
        team.model.plant.SetPositions(context, q[order])
        grasp = holder.CalcPoseInWorld(context).translation()
        for path, force, _ in arrows:
            set_arrow(meshcat, path, grasp, FORCE_SCALE * force[:, index], t)

    meshcat.DeleteRecording()
    draw(frames[0], 0.0)
    meshcat.StartRecording(rate, set_visualizations_while_recording=False)
    for frame, index in enumerate(frames):
        draw(index, (frame + 0.5) / rate)
    meshcat.StopRecording()
    meshcat.PublishRecording()
    if set_camera:  # the live view sets it once: a viewer's own camera is kept
        meshcat.SetCameraPose(*CAMERA)


def recording_html(team, log, desired_path=None) -> str:
    """One self-contained HTML page of a trial's recording."""
    # checked before a Meshcat exists: an error's traceback would hold it past this call, and
    # a Meshcat freed by the garbage collector on another thread aborts the process
    check_log(team, log)
    meshcat = offline_meshcat()
    record(SpatialScene(team, meshcat), log, desired_path)
    return meshcat.StaticHtml()


def write_recordings(results_dir, team, desired_path=None, trials=None) -> list[pathlib.Path]:
    """results_dir/figures/trial_NNNN.html for each kept trial (default: every log);
    desired_path: a function of a log's times giving the desired box path (3, samples)."""
    logs = logged_trials(results_dir)
    paths = []
    for trial in sorted(logs) if trials is None else list(trials):
        with np.load(logs[trial]) as data:
            log = {name: data[name] for name in data.files}
        try:
            html = recording_html(
                team, log, None if desired_path is None else desired_path(log["times"])
            )
        except GeometryError as error:
            from .results import ResultsError

            raise ResultsError(f"{logs[trial]}: {error}") from None
        path = recording_path(results_dir, trial)
        path.parent.mkdir(parents=True, exist_ok=True)
        temporary = path.with_name(path.name + ".partial")
        temporary.write_text(packed_page(html))  # mesh robots' pages packed (<= 10 MB)
        temporary.replace(path)
        paths.append(path)
    return paths


class SpatialLiveView(LiveView):
    """`mm-drake run --meshcat` for a spatial team: mm_drake.meshcat_scene.LiveView drawing
    each offered trial in 3D (the scene and the replay of this module)."""

    @property
    def spatial(self):
        return self.team

    def _make_scene(self):
        return SpatialScene(self.team, self.meshcat)

    def _draw(self, log, desired_path) -> None:
        arrays = log.arrays() if hasattr(log, "arrays") else log
        record(self.scene, arrays, desired_path, set_camera=not self.shown)
