"""The 3D drawing of a spatial team (mm_drake.teams.spatial) for
mm_drake.viewer.meshcat_scene.Scene: the
arms as their model files draw them and the held box, in a second MultibodyPlant built from the
same description with its visual geometry (mm_drake.teams.spatial.build_model with a SceneGraph;
never simulated); the force arrows' scale, the floor and the camera of its recordings."""

from __future__ import annotations

from ..teams.spatial import TeamModel, build_model

FORCE_SCALE = 0.02  # m of arrow per N: a 10 N squeeze is a 0.2 m arrow
FLOOR_RGBA = (0.85, 0.85, 0.82, 1.0)
CAMERA = ((1.2, -2.0, 1.1), (0.0, 0.0, 0.35))  # where the camera is and what it looks at, m


def drawing_model(team, scene_graph) -> TeamModel:
    """The drawing plant of a spatial team (finalized), registered with `scene_graph`; its
    q_index maps the team's joints to the plant's positions."""
    return build_model(team.scene_model(), scene_graph=scene_graph)
