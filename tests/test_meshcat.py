"""The arms in Meshcat: the drawing plant's geometry, replaying a log, the recordings on disk, the
live view, and a real browser's screenshot of both (headless Chromium, WebGL in software)."""

import base64
import colorsys
import re
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from mm_drake import cli
from mm_drake.cli import commands
from mm_drake.experiment.results import ResultsError
from mm_drake.paper import kinematics
from mm_drake.teams.planar import PAPER_TEAM, load_team
from mm_drake.testing import browser
from mm_drake.viewer import meshcat_scene as ms

from conftest import FINAL_Q2, INITIAL_Q2

BROWSER = browser.find_browser()
needs_browser = pytest.mark.skipif(
    BROWSER is None,
    reason="no headless Chromium on PATH: scripts/setup.sh installs Debian's "
    "chromium-headless-shell with apt-get where it runs as root",
)
WINDOW = (900, 700)


def trial_log(duration=0.5, dt=0.005):
    """A log as trials.py writes it: the chain moves from the paper's initial to its final
    pose; lambda = (5 s, 1, 0.2), lambda^d = (5 s, 0, 0), s rising from 0 to 1."""
    times = np.arange(0.0, duration + dt / 2, dt)
    s = 0.5 - 0.5 * np.cos(np.pi * times / duration)
    q2 = INITIAL_Q2[:, None] + (FINAL_Q2 - INITIAL_Q2)[:, None] * s
    q = np.array([kinematics.closed_chain_pose(x) for x in q2.T]).T
    return {
        "times": times,
        "state": np.vstack([q, np.zeros_like(q)]),
        "q2_desired": q2,
        "lambda": np.vstack([5 * s, np.ones_like(s), 0.2 * np.ones_like(s)]),
        "lambda_desired": np.vstack([5 * s, 0 * s, 0 * s]),
        "tips": np.array([kinematics.tip_positions(x)[0] for x in q.T]).T,
    }


# ---------------------------------------------------------------- geometry


def _turned_team():
    """three-arms with its first base turned by 30 deg: a planar team whose drawing must turn
    too."""
    import dataclasses as dc

    from mm_drake.teams.planar import PlanarTeam

    d = load_team("three-arms").description
    return PlanarTeam(dc.replace(d, arms=[dc.replace(d.arms[0], base_angle_deg=30.0), *d.arms[1:]]))


def test_the_paper_teams_drawing_is_section_6(rng):
    """Robot 1 (1, 1, 0.5 m) at (0, 0), robot 2 (1, 0.5 m) at (1, 0), the two last links the
    common link; the force drawn where the two tips hold the object."""
    geometry = PAPER_TEAM.scene_model()
    assert geometry.bases == ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0))
    assert geometry.lengths == ((1.0, 1.0, 0.5), (1.0, 0.5))
    assert geometry.object_links == ((0, 2), (1, 1)) and geometry.force_arm == 1
    for _ in range(5):
        q = kinematics.closed_chain_pose(INITIAL_Q2 + rng.uniform() * (FINAL_Q2 - INITIAL_Q2))
        np.testing.assert_allclose(
            PAPER_TEAM.grasp_point(q), kinematics.tip_positions(q)[0], atol=1e-9
        )


@pytest.mark.parametrize("name", ["paper", "paper-generic", "three-arms", "turned"])
def test_drawing_plant_puts_each_link_where_the_team_does(name, rng):
    """Through MultibodyPositionToGeometryPose and SceneGraph: the centre of every link's box
    is the middle of that link, every joint disc on its joint, as the team's own kinematics
    (Team.arm_points) put them, for a general q (also off the closed chain), at closed poses
    along the configured path, and for a team with a turned base."""
    from pydrake.geometry import Meshcat, MeshcatParams

    from mm_drake.config import load_config
    from mm_drake.report.plotting import desired_task

    team = _turned_team() if name == "turned" else load_team(name)
    poses = [rng.uniform(-np.pi, np.pi, team.sizes.joints) for _ in range(3)]
    if name != "turned":
        config = load_config("working" if name.startswith("paper") else name, [f"system={name}"])
        q2 = desired_task(config)["q2"]
        poses += team.poses_along(q2[:, :: q2.shape[1] // 4].T)
    meshcat = Meshcat(MeshcatParams(host="localhost", port=0, show_stats_plot=False))
    scene = ms.Scene(team, meshcat)
    assert scene.diagram.get_name() == "arm_scene"
    scene_graph = scene.scene_graph
    for q in poses:
        scene.publish(0.0, q)
        sg_context = scene_graph.GetMyContextFromRoot(scene.context)
        query = scene_graph.get_query_output_port().Eval(sg_context)
        inspector = query.inspector()
        centres = {
            inspector.GetName(g).split("::")[-1]: query.GetPoseInWorld(g).translation()
            for g in inspector.GetAllGeometryIds()
        }
        arms = team.arm_points(q)
        for i, joints in enumerate(arms):
            for k in range(len(joints) - 1):
                np.testing.assert_allclose(
                    centres[f"arm{i}_link{k}"][:2], (joints[k] + joints[k + 1]) / 2, atol=1e-12
                )
                np.testing.assert_allclose(centres[f"arm{i}_joint{k}"][:2], joints[k], atol=1e-12)
        bar = 1 if team.scene_model().object_bar else 0
        assert len(centres) == sum(2 * (len(j) - 1) + 1 for j in arms) + bar


# ---------------------------------------------------------------- replaying a log


def test_replay_of_a_log():
    log = trial_log()
    team = PAPER_TEAM
    replay = ms.Replay.from_log(log, team)
    assert replay.q.shape == (5, len(log["times"]))
    # 200 samples/s drawn at 50 frames/s: every 4th sample, and the last
    frames = replay.frames()
    assert replay.stride() == 4 and frames[0] == 0 and frames[-1] == len(log["times"]) - 1
    assert set(np.diff(frames[:-1])) == {4}
    # the desired object path is the tip of the closed chain at q2^d: here the logged tip
    np.testing.assert_allclose(replay.desired_path, log["tips"], atol=1e-9)
    np.testing.assert_array_equal(replay.force, log["lambda"][:2])
    view = replay.view(team)
    every_joint = np.vstack([np.vstack(team.arm_points(q)) for q in replay.q.T])
    assert view.xmin < every_joint[:, 0].min() and view.ymax > every_joint[:, 1].max()
    bad = dict(log, state=log["state"][:, :-1])
    with pytest.raises(ms.GeometryError, match=r"^log.state: must be \(5 positions"):
        ms.Replay.from_log(bad, team)


def test_ribbon_is_a_strip_of_the_width_along_the_path():
    points = np.array([[0.0, 1.0, 2.0, 2.0], [0.0, 0.0, 0.0, 0.0]])  # a repeated last point
    vertices, faces = ms.ribbon(points, 0.1)
    assert vertices.shape == (3, 6) and faces.shape == (3, 4)
    np.testing.assert_allclose(vertices[1], [0.05, -0.05] * 3)
    np.testing.assert_allclose(vertices[0], [0, 0, 1, 1, 2, 2])
    assert faces.max() == 5


def test_recordings_of_the_kept_trials(tmp_path):
    (tmp_path / "logs").mkdir()
    for trial in (1, 12):
        np.savez_compressed(tmp_path / "logs" / f"trial_{trial:04d}.npz", **trial_log())
    paths = ms.write_recordings(tmp_path)
    assert paths == [
        tmp_path / "figures" / "trial_0001.html",
        tmp_path / "figures" / "trial_0012.html",
    ]
    html = paths[0].read_text()
    assert html.startswith("<!DOCTYPE html>")
    # the page's scene: Meshcat's commands, msgpack in base64 data URIs
    commands = b"".join(
        base64.b64decode(data)
        for data in re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    )
    for name in (
        b"arm0_link0",
        b"arm1_link1",
        b"/drake/mm_drake/force",
        b"/drake/mm_drake/desired_path",
        b"set_animation",
    ):
        assert name in commands, name
    assert not list((tmp_path / "figures").glob("*.partial"))


def test_a_log_without_the_state_is_one_clear_error(tmp_path):
    (tmp_path / "logs").mkdir()
    log = trial_log()
    del log["state"]
    np.savez_compressed(tmp_path / "logs" / "trial_0003.npz", **log)
    with pytest.raises(ResultsError, match=r"trial_0003.npz: log.state: missing"):
        ms.write_recordings(tmp_path)
    with pytest.raises(FileNotFoundError, match="no log of trial 4"):
        ms.write_recording(tmp_path, 4)


# ---------------------------------------------------------------- freed on their own thread

# A Drake Meshcat freed on another thread than the one that made it aborts the process
# (meshcat.cc, ~Impl). A scene's Meshcat sits in reference cycles, so the garbage collector frees
# it, on whatever thread collects: in the test suite that was a Dask cluster's thread, after the
# recordings' tests (a fatal abort at 82%). Each case drops a Meshcat, then collects on another
# thread: the process must survive.
_AFTER = """
import gc, pathlib, sys, threading
from mm_drake.viewer import meshcat_scene as ms
from mm_drake.experiment import results
folder = pathlib.Path(sys.argv[2])
case = sys.argv[1]
gc.collect()
if case == "recording":
    ms.write_recordings(folder)
elif case == "live view":
    live = ms.LiveView()
    live.offer(1, results.read_log(folder / "logs" / "trial_0001.npz"))
    live.close()
    del live
thread = threading.Thread(target=gc.collect)
thread.start()
thread.join()
print("survived", case)
"""


@pytest.mark.parametrize("case", ["recording", "live view"])
def test_a_dropped_meshcat_is_freed_on_its_own_thread(case, tmp_path):
    (tmp_path / "logs").mkdir()
    np.savez_compressed(tmp_path / "logs" / "trial_0001.npz", **trial_log(duration=0.1))
    done = subprocess.run(
        [sys.executable, "-c", _AFTER, case, str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0 and f"survived {case}" in done.stdout, done.stderr[-2000:]


@pytest.mark.parametrize("scheduler", [None, "tcp://127.0.0.1:1"])
def test_a_sweeps_client_starts_after_the_callers_garbage_is_freed(scheduler, monkeypatch):
    """The Dask client and a local cluster run threads in this process: whatever cyclic garbage
    the caller left (e.g. a Meshcat, in a script that recorded a run first) is freed before
    they start, on the caller's thread. The collector is off here, so only client_for frees
    it."""
    import gc
    import weakref

    import dask.distributed

    from mm_drake.experiment import cluster

    class Garbage:
        pass

    garbage = Garbage()
    garbage.cycle = garbage
    alive = weakref.ref(garbage)
    freed_before = []

    def start(*args, **kwargs):
        freed_before.append(alive() is None)
        raise OSError("not started in this test")

    monkeypatch.setattr(dask.distributed, "LocalCluster", start)
    monkeypatch.setattr(cluster, "probe", start)
    gc.disable()
    try:
        del garbage
        with pytest.raises((OSError, cluster.SweepError)):
            with cluster.client_for(scheduler, 1):
                pass
    finally:
        gc.enable()
    assert freed_before == [True]


# ---------------------------------------------------------------- the live view


def test_live_view_replays_a_trial_unless_the_last_is_still_playing():
    now = [100.0]
    live = ms.LiveView(clock=lambda: now[0])
    assert live.url.startswith("http://localhost:")
    log = trial_log(duration=0.5)
    assert live.offer(1, log)
    now[0] += 0.2  # trial 1's replay (0.5 s) is still playing
    assert not live.offer(2, log) and not live.offer(3, log)
    now[0] += 0.31
    assert live.offer(4, log)
    now[0] += 0.1
    assert not live.offer(5, log)
    live.finish()  # the last trial offered is drawn at the end
    assert live.shown == [1, 4, 5]
    live.finish()
    assert live.shown == [1, 4, 5]


def test_run_with_meshcat_prints_its_address(tmp_path, capsys):
    assert (
        cli.main(
            [
                "run",
                "--config",
                "working",
                "--trials",
                "2",
                "--out",
                str(tmp_path),
                "--set",
                "simulation.trial_duration=0.2",
                "--no-figures",
                "--quiet",
                "--meshcat",
            ]
        )
        == 0
    )
    printed = capsys.readouterr().out
    assert "mm-drake: live view (Meshcat) at http://localhost:" in printed


# ---------------------------------------------------------------- a real browser

ARM_HUES = [colorsys.rgb_to_hsv(*rgb)[0] * 360 for rgb in ms.ARM_RGBA]


def _hsv(window):
    rgb = window.reshape(-1, 3) / 255.0
    return np.array([colorsys.rgb_to_hsv(*p) for p in rgb])


def _fraction(image, pixel, test, half=3):
    x, y = (int(np.rint(c)) for c in pixel)
    window = image[max(y - half, 0) : y + half + 1, max(x - half, 0) : x + half + 1]
    hsv = _hsv(window)
    return float(np.mean([test(*p) for p in hsv])) if len(hsv) else 0.0


def _arm_colour(i):
    # Meshcat's lighting shifts a hue: measured in headless Chromium, blue 205 -> 199 deg,
    # orange 28 -> 36, green 120 -> 104-106 (three-arms' third arm); the arm hues of
    # ARM_RGBA's first three are at least 85 deg apart
    hue = ARM_HUES[i]
    return lambda h, s, v: (
        min(abs(h * 360 - hue), 360 - abs(h * 360 - hue)) < 20 and s > 0.35 and v > 0.35
    )


def _object_grey(h, s, v):
    return s < 0.12 and 0.35 < v < 0.8


def _links(team):
    """{(arm, link)} of every link of a planar team."""
    return {
        (i, k) for i, lengths in enumerate(team.scene_model().lengths) for k in range(len(lengths))
    }


def _link_points(team, q, fractions=(0.3, 0.5, 0.7)):
    """(arm, link, point) at fractions along every link at q (away from the joint discs)."""
    for i, joints in enumerate(team.arm_points(q)):
        for k in range(len(joints) - 1):
            for f in fractions:
                yield i, k, joints[k] + f * (joints[k + 1] - joints[k])


def drawn_links(png, team, q, view):
    """The links drawn in their colour where the projection of q puts them: {(arm, link)}
    whose every sample point is at least half of that colour."""
    image = np.asarray(Image.open(png).convert("RGB"))
    assert image.shape[:2] == (WINDOW[1], WINDOW[0])
    found = {}
    for i, k, point in _link_points(team, q):
        test = _object_grey if (i, k) in team.scene_model().object_links else _arm_colour(i)
        ok = _fraction(image, view.pixel(point, image.shape[0]), test) >= 0.5
        found[(i, k)] = found.get((i, k), True) and ok
    return {link for link, ok in found.items() if ok}


def _assert_final_pose_drawn(png, team, log, view):
    q_first, q_last = log["state"][:5, 0], log["state"][:5, -1]
    assert drawn_links(png, team, q_last, view) == _links(team)
    # the recording has played: where the first pose's arms were (and the last's are not),
    # there is no arm colour any more
    image = np.asarray(Image.open(png).convert("RGB"))
    last_links = [(j[k], j[k + 1]) for j in team.arm_points(q_last) for k in range(len(j) - 1)]
    moved = 0
    for i, k, point in _link_points(team, q_first):
        if (i, k) in team.scene_model().object_links or min(
            _distance(point, a, b) for a, b in last_links
        ) < 0.1:
            continue
        moved += 1
        assert _fraction(image, view.pixel(point, image.shape[0]), _arm_colour(i)) < 0.1
    assert moved >= 3
    # the force arrow (crimson) half-way along lambda, from the grasp
    grasp = team.grasp_point(q_last)
    middle = grasp + 0.5 * ms.FORCE_SCALE * log["lambda"][:2, -1]
    crimson = colorsys.rgb_to_hsv(*ms.FORCE_RGBA)[0] * 360
    assert (
        _fraction(
            image,
            view.pixel(middle, image.shape[0]),
            lambda h, s, v: (
                min(abs(h * 360 - crimson), 360 - abs(h * 360 - crimson)) < 20 and s > 0.3
            ),
            half=1,
        )
        >= 0.5
    )


def _distance(p, a, b):
    t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    return float(np.hypot(*(p - (a + t * (b - a)))))


@needs_browser
def test_browser_shows_the_arms_of_a_recording(tmp_path):
    """A recording written by write_recording, opened from disk by headless Chromium: once it
    has played, each link is in its colour where the last logged q puts it, the first pose is
    gone, the force arrow is drawn; the same page without the links' geometry fails the
    check (the check sees arms, not just a page)."""
    (tmp_path / "logs").mkdir()
    log = trial_log()
    np.savez_compressed(tmp_path / "logs" / "trial_0001.npz", **log)
    page = ms.write_recording(tmp_path, 1)
    team = PAPER_TEAM
    view = ms.Replay.from_log(log, team).view(team)
    png = browser.screenshot(page, tmp_path / "shot.png", size=WINDOW)
    _assert_final_pose_drawn(png, team, log, view)

    html, control_view = ms.recording_html(ms.Replay.from_log(log, team), team, draw_links=False)
    assert control_view == view
    (tmp_path / "control.html").write_text(html)
    control = browser.screenshot(tmp_path / "control.html", tmp_path / "control.png", size=WINDOW)
    assert drawn_links(control, team, log["state"][:5, -1], view) == set()


@needs_browser
def test_browser_shows_the_arms_of_the_live_view(tmp_path):
    """The live view's page, served by its Meshcat server: the trial offered has been replayed
    and the arms are at its last pose."""
    live = ms.LiveView()
    log = trial_log()
    assert live.offer(1, log)
    png = browser.screenshot(live.url, tmp_path / "live.png", size=WINDOW)
    team = PAPER_TEAM
    _assert_final_pose_drawn(png, team, log, ms.Replay.from_log(log, team).view(team))


def _short_trial(name):
    from mm_drake.config import load_config
    from mm_drake.studies.run import TrialRunner

    config = load_config(name, ["simulation.trial_duration=0.3"])
    return config, TrialRunner(config).run_trial(1)


@pytest.mark.parametrize("name, arms", [("three-arms", 3), ("spatial-pair", None)])
def test_live_view_draws_the_configs_own_team(name, arms, tmp_path, monkeypatch):
    """`mm-drake run --meshcat` on another team draws that team (was: always the paper's
    pair): three planar arms, or the spatial pair in 3D, with the desired object path."""
    from mm_drake.config import load_config

    views, real_init, real_close = [], ms.LiveView.__init__, ms.LiveView.close
    closing = []  # what each view showed when the command closed it

    def kept(self, *args, **kwargs):  # every view made, the spatial one (a subclass) too
        real_init(self, *args, **kwargs)
        views.append(self)

    def close(self):
        closing.append(
            (self.scene.diagram.get_name(), self.meshcat.HasPath(f"{ms.PREFIX}/desired_path"))
        )
        real_close(self)

    monkeypatch.setattr(ms.LiveView, "__init__", kept)
    monkeypatch.setattr(ms.LiveView, "close", close)
    out = tmp_path / "out"
    short = ["--set", "simulation.trial_duration=0.3", "--no-figures", "--quiet"]
    assert (
        cli.main(["run", "--config", name, "--trials", "1", "--out", str(out), "--meshcat", *short])
        == 0
    )
    (live,) = views
    team = load_config(name).team()
    assert live.team is team and live.team.dimension == (3 if arms is None else 2)
    if arms is not None:
        assert len(team.scene_model().bases) == arms
    # closed by the command (its Meshcat freed on this thread), after drawing the desired path
    assert closing == [("spatial_scene" if arms is None else "arm_scene", True)]
    assert live.shown == [1] and live.meshcat is None


@needs_browser
def test_browser_shows_three_arms_in_the_live_view(tmp_path):
    """The live view of three-arms, served by its Meshcat server: every link of the three
    arms in its colour where the trial's last pose puts it."""
    config, log = _short_trial("three-arms")
    live = commands.live_view(config)
    assert live.offer(1, log)
    png = browser.screenshot(live.url, tmp_path / "live.png", size=WINDOW)
    team, q_last = live.team, log.state[: config.team().sizes.joints, -1]
    view = ms.Replay.from_log(log.arrays(), team).view(team)
    assert drawn_links(png, team, q_last, view) == _links(team)


def test_the_spatial_live_view_sets_its_camera_once(monkeypatch):
    """Like the planar one, the 3D live view keeps a viewer's camera after the first replay."""
    from pydrake.geometry import Meshcat

    from mm_drake.config import load_config

    config, log = _short_trial("spatial-pair")
    calls = []
    real = Meshcat.SetCameraPose
    monkeypatch.setattr(
        Meshcat, "SetCameraPose", lambda self, *a, **k: (calls.append(a), real(self, *a, **k))
    )
    live = ms.LiveView(load_config("spatial-pair").team())
    for trial in (1, 2, 3):
        live.show(trial, log)
    assert live.shown == [1, 2, 3] and len(calls) == 1
