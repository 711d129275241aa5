"""Resolving a config for its team: the one named step between loading a config and using it.

Loading (`load_config`, `Config.validate`) checks the fields: each against its `setting(...)`,
the lists sized to the system, the checks of several fields. `resolve` then does, once per
config in a process, what needs the team's geometry:

- the start and end of the task set from the object's poses (trajectory.object_initial_* /
  object_final_*: the closed poses solved by inverse kinematics, mm_drake.teams.start_pose);
- the desired path checked in reach and away from singular poses, and the start pose with
  scenario.initial_offset_deg;
- every trial's task drawn (config.tasks: a family's draws, each feasible);
- the real loop resolved for the team (config.loop: delays in samples, effort limits and
  friction from the model files);
- the closed pose every trial starts at.

What it returns (`Resolved`) is what the diagram (mm_drake.diagram.build_diagram), the trial
runner, `mm-drake run --check` and the bench build from; its `config` is the resolved config
(frozen), the one results directories keep. A problem is a ConfigError naming the field.
"""

# No `from __future__ import annotations`: Resolved's fields are read by NamedTuple.
import typing

import numpy as np

from .loop import LoopPlan, loop_plan
from .schema import Config, as_config
from .tasks import TaskPlan, task_plan
from .validation import check_geometry, posed, remember, snapshot


class Resolved(typing.NamedTuple):
    """A config resolved for its team (`resolve`): `config` (validated, its task's poses set,
    frozen), `team` (the cooperative system, config.team()), `tasks` (every trial's task),
    `loop` (the real loop for the team) and `start` (q, rad: the closed pose at q2^d(0) plus
    scenario.initial_offset_deg, where every trial starts at rest)."""

    config: Config
    team: typing.Any
    tasks: TaskPlan
    loop: LoopPlan
    start: np.ndarray


# (id of the team, snapshot of a validated config) -> Resolved; the resolved configs themselves
# by id (a Resolved keeps its config alive, so that the id stays its own).
RESOLVED: dict = {}
BY_ID: dict = {}


def resolve(config) -> Resolved:
    """`config` (a Config, the name of one or a YAML file, or a Resolved) validated and resolved
    for its team, once per config in a process (an equal config resolved before returns at
    once). Raises ConfigError naming the field."""
    if isinstance(config, Resolved):
        return config
    config = as_config(config)
    team = config.team()  # the system's team as loaded now (a test or benchmark may swap it)
    known = BY_ID.get(id(config))
    if known is not None and known.config is config and known.team is team:
        return known
    config = config.validate()
    key = (id(team), snapshot(config))
    known = RESOLVED.get(key)
    if known is not None and known.team is team:
        return known
    resolved_config = posed(config, team)
    check_geometry(resolved_config, team)
    resolved_config._freeze()
    tasks = task_plan(resolved_config, team)
    t, offset = resolved_config.trajectory, resolved_config.scenario.initial_offset_deg
    start = team.closed_chain_pose(np.radians(np.add(t.q2_initial_deg, offset)))
    resolved = Resolved(resolved_config, team, tasks, loop_plan(resolved_config, team), start)
    if len(BY_ID) >= 4096:
        BY_ID.clear()
    BY_ID[id(resolved_config)] = resolved
    remember(RESOLVED, key, resolved)
    if resolved_config is not config:
        remember(RESOLVED, (id(team), snapshot(resolved_config)), resolved)
    return resolved


def resolved_config(config) -> Config:
    """The resolved config of `config` (resolve(config).config)."""
    return resolve(config).config


__all__ = ["Resolved", "resolve", "resolved_config"]
