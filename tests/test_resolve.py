"""The one step that resolves a config for its team (mm_drake.config.resolve): loading checks
the fields and solves nothing; `resolve` solves the task's poses from the object's, checks the
path, draws the tasks and resolves the loop, once per config in a process; the diagram, the
trial runner, `mm-drake run --check`, sweeps and the bench all go through it."""

import dataclasses as dc

import numpy as np
import pytest
from test_robots import object_pose

from mm_drake import cli
from mm_drake.config import resolve as resolve_module
from mm_drake.config.loop import loop_plan
from mm_drake.config.resolve import Resolved, resolve
from mm_drake.config.schema import ConfigError, load_config
from mm_drake.config.tasks import task_plan
from mm_drake.diagram.closed_loop import build_diagram, initial_pose, make_plant_and_controller
from mm_drake.experiment.bench_suite import config_digests
from mm_drake.experiment.sweep import Task
from mm_drake.studies.run import TrialRunner
from mm_drake.teams import start_pose
from mm_drake.teams.planar import load_team


@pytest.fixture
def counts(monkeypatch):
    """How often the inverse kinematics of the task's poses (start_pose.task_q2) and the
    geometry checks (validation.check_geometry, as resolve calls it) run."""
    counted = {"ik": 0, "geometry": 0}

    def counting(name, function):
        def call(*args, **kwargs):
            counted[name] += 1
            return function(*args, **kwargs)

        return call

    monkeypatch.setattr(resolve_module, "RESOLVED", {})  # nothing resolved before the test
    monkeypatch.setattr(resolve_module, "BY_ID", {})
    monkeypatch.setattr(start_pose, "task_q2", counting("ik", start_pose.task_q2))
    monkeypatch.setattr(
        resolve_module, "check_geometry", counting("geometry", resolve_module.check_geometry)
    )
    return counted


def start_as_object_pose(name="ur5-pair"):
    """--set overrides stating `name`'s shipped start as the object's pose, q2 left at zeros
    (resolve sets it), and the shipped q2 (deg)."""
    team, shipped = load_team(name), load_config(name).trajectory
    xyz, rpy = object_pose(team, team.closed_chain_pose(np.radians(shipped.q2_initial_deg)))
    zeros = [0.0] * team.sizes.independent
    sets = [
        f"trajectory.object_initial_xyz={xyz}",
        f"trajectory.object_initial_rpy_deg={rpy}",
        f"trajectory.q2_initial_deg={zeros}",
    ]
    return sets, shipped.q2_initial_deg


def test_loading_solves_no_pose_and_resolving_solves_it_once(counts):
    sets, shipped = start_as_object_pose()
    config = load_config("ur5-pair", sets)
    assert counts == {"ik": 0, "geometry": 0}  # the fields checked, nothing solved
    assert not any(config.trajectory.q2_initial_deg)
    resolved = resolve(config)
    assert counts == {"ik": 1, "geometry": 1}
    assert np.abs(np.subtract(resolved.config.trajectory.q2_initial_deg, shipped)).max() < 1e-9
    assert resolved.config.validated and resolved.config is not config
    again = [resolve(config), resolve(resolved), resolve(resolved.config)]
    again.append(resolve(load_config("ur5-pair", sets)))  # an equal config, loaded anew
    assert all(r is resolved for r in again) and counts == {"ik": 1, "geometry": 1}


def test_a_resolved_config_holds_what_the_diagram_is_built_from():
    """`Resolved`'s parts are the ones the lower-level functions give for the posed config."""
    config = load_config("task-family", ["trials=6", "tasks.held_out=2"])
    r = resolve(config)
    assert isinstance(r, Resolved) and r.team is config.team()
    assert r.tasks == task_plan(r.config, r.team) and r.tasks.phases[-1] == "held_out"
    for mine, theirs in zip(r.loop, loop_plan(r.config, r.team)):
        assert np.array_equal(mine, theirs) if mine is not None else theirs is None
    expected = r.team.closed_chain_pose(np.radians(r.config.trajectory.q2_initial_deg))
    assert np.array_equal(r.start, expected) and np.array_equal(initial_pose(config), r.start)
    offset = resolve(load_config("working", ["scenario.initial_offset_deg=[2, -1]"]))
    q2 = np.radians(np.add(offset.config.trajectory.q2_initial_deg, [2, -1]))
    assert np.allclose(offset.start, offset.team.closed_chain_pose(q2))


def test_the_diagram_the_runner_and_run_check_resolve_once(counts, tmp_path, capsys):
    """`mm-drake run --check` (load, TrialRunner, build_diagram): the pose solved once, the
    geometry checked once, the diagram built at the resolved start."""
    sets, shipped = start_as_object_pose()
    argv = ["run", "--check", "--config", "ur5-pair", "--out", str(tmp_path / "run")]
    assert cli.main(argv + [f"--set={s}" for s in sets]) == 0
    assert "the diagram builds" in capsys.readouterr().out
    assert counts == {"ik": 1, "geometry": 1}
    runner = TrialRunner(load_config("ur5-pair", sets))  # resolved before: nothing solved
    assert counts == {"ik": 1, "geometry": 1}
    assert runner.resolved is resolve(runner.config)
    assert np.abs(np.subtract(runner.config.trajectory.q2_initial_deg, shipped)).max() < 1e-9
    plant = runner.diagram.GetSubsystemByName("plant")
    context = plant.GetMyContextFromRoot(runner.diagram.CreateDefaultContext())
    x = context.get_continuous_state_vector().CopyToVector()
    assert np.array_equal(x[: runner.team.sizes.joints], runner.resolved.start)


def test_the_bench_and_sweeps_resolve_each_config(tmp_path):
    """The bench's digests are of the resolved config; a pose out of reach is refused there,
    naming the task, as a sweep file's task is."""
    sets, _ = start_as_object_pose()
    good = Task("ur5", "network", "", "ur5-pair", tuple(sets), ())
    digest = config_digests([good])["ur5"]
    import hashlib

    resolved = resolve(load_config("ur5-pair", sets)).config
    assert digest == hashlib.sha256(resolved.to_yaml().encode()).hexdigest()
    far = Task("far", "network", "", "ur5-pair", ("trajectory.object_initial_xyz=[0, 0, 4]",), ())
    with pytest.raises(ConfigError, match=r"^bench task far: trajectory.object_initial_xyz: "):
        config_digests([far])
    sweep = tmp_path / "sweep.yaml"
    far_set = "['trajectory.object_initial_xyz=[0, 0, 4]']"
    sweep.write_text(f"variants:\n  - {{name: far, config: ur5-pair, set: {far_set}}}\n")
    from mm_drake.experiment.sweep import load_sweep

    with pytest.raises(ConfigError, match=r"^sweep task far: trajectory.object_initial_xyz: "):
        load_sweep(sweep)


def test_the_lower_functions_take_a_resolved_config_and_name_it_otherwise():
    config = load_config("working")
    with pytest.raises(TypeError, match="^make_plant_and_controller: takes a resolved config"):
        make_plant_and_controller(config)
    plant, controller = make_plant_and_controller(resolve(config))
    assert plant.num_input_ports() and controller.num_output_ports()
    diagram = build_diagram(dc.replace(config, trials=3))  # a Config: build_diagram resolves it
    assert diagram.HasSubsystemNamed("plant") and diagram.HasSubsystemNamed("compensator")
