"""The task of each trial: the config's `tasks:` section made into a plan of tasks, drawn
reproducibly by seed (docs/REFERENCE.md, tasks).

A task (`TrialTask`) is what the reference generator follows and the plant carries in one trial:
the goal of the independent joints q2, the via-points on the way (pick, carry, place), the speed
alpha, the squeeze force lambda^d as t -> infinity and a payload at the held object. The start
is the trajectory section's, so every trial starts at the same closed pose.

`tasks.kind: fixed` (the default, and the paper's): every trial runs the trajectory section's
task. `family`: trial p's task is drawn from the section's ranges, around the trajectory
section's task, with the generator seeded by (tasks.seed, phase, task number): the training
tasks (cycled when tasks.train_tasks is given) and, in the last tasks.held_out trials, tasks
drawn apart from them (held out of training: the learning is frozen there, by the trial runner).
A draw is refused when its path leaves the closed chain's reach, passes near a singular pose or
outside a joint limit (the team's `check_path`, 101 poses over the trial and the goal), comes
closer to a singular pose than tasks.singular_margin times the trajectory section's own task
does (the smallest singular value of the dependent joints' block J1 of the constraint Jacobian:
the closed loop fails well before the chain's own singularity), where the controller's model
M~ (eq. 3 on the parameters the controller believes, n x n) changes its number of negative
eigenvalues or has one smaller in magnitude than tasks.singular_margin times its least along
the trajectory section's task (the paper's estimated parameters are not a physical set: its M~
is indefinite, and where a path takes it through a singular pose eq. 7's Delta_v = M~^-1 [...]
is unbounded there; the networks learn from Delta_v), or when
the torque that holds the chain at a pose of the path with its lambda^d and payload exceeds an
effort limit of the team's model files (mm_drake.teams.limits; the acceleration's share is left
out); each refusal is counted by its reason, and the draw is tried again (tasks.attempts times).
A task with no feasible draw is a ConfigError: nothing is simulated."""

from __future__ import annotations

import dataclasses as dc
import math
from typing import NamedTuple

import numpy as np

from ..core.checks import ConfigError
from ..core.trajectory import segment_profile

PHASES = ("fixed", "train", "held_out")
# The reasons a draw is refused, in the order they are reported.
REJECTIONS = ("unreachable", "singular", "nominal_singular", "joint_limits", "effort_limits")
PATH_SAMPLES = 101
_PLANS: dict = {}


@dc.dataclass(frozen=True)
class TrialTask:
    """One trial's task: goal_deg (k, q2 as t -> infinity), via_deg (per via-point k values),
    alpha (1/s), lambda_final (m), payload (kg at the held object, besides the scenario's)."""

    goal_deg: tuple
    via_deg: tuple
    alpha: float
    lambda_final: tuple
    payload: float

    def features(self) -> np.ndarray:
        """The task as numbers (goal, via-points, log alpha, lambda^d, payload): what the
        distance between tasks is measured on."""
        return np.array(
            [
                *self.goal_deg,
                *(x for via in self.via_deg for x in via),
                math.log(self.alpha),
                *self.lambda_final,
                self.payload,
            ]
        )


@dc.dataclass(frozen=True)
class TaskPlan:
    """The task of every trial of a config: per trial (index p - 1) its phase (fixed, train,
    held_out), its task's number within the phase (1-based), the task and its distance from the
    training tasks (0 for a training task: see `task_distances`); the draws refused, by
    reason."""

    phases: tuple
    numbers: tuple
    tasks: tuple
    distances: tuple
    rejected: tuple  # (reason, count) in REJECTIONS' order

    def task(self, trial: int) -> TrialTask:
        return self.tasks[trial - 1]

    def phase(self, trial: int) -> str:
        return self.phases[trial - 1]

    def rows(self) -> list[dict]:
        """tasks.csv: one row per trial (docs/REFERENCE.md, the results directory)."""
        rows = []
        for p, (phase, number, task, distance) in enumerate(
            zip(self.phases, self.numbers, self.tasks, self.distances), start=1
        ):
            row = {"trial": p, "phase": phase, "task": number}
            row.update({f"goal_deg_{j + 1}": x for j, x in enumerate(task.goal_deg)})
            for i, via in enumerate(task.via_deg):
                row.update({f"via{i + 1}_deg_{j + 1}": x for j, x in enumerate(via)})
            row["alpha"] = task.alpha
            row.update({f"lambda_final_{j + 1}": x for j, x in enumerate(task.lambda_final)})
            row["payload"] = task.payload
            row["distance"] = distance
            rows.append(row)
        return rows


def fixed_task(config) -> TrialTask:
    """The trajectory section's task (no via-point, no payload of its own)."""
    t = config.trajectory
    return TrialTask(
        tuple(float(x) for x in t.q2_final_deg),
        (),
        float(t.alpha),
        tuple(float(x) for x in t.lambda_final),
        0.0,
    )


def segment_starts(config) -> tuple:
    """When each segment of a task's path starts (s): j T / (via_points + 1)."""
    count = config.tasks.via_points + 1 if config.tasks.kind == "family" else 1
    return tuple(j * config.simulation.trial_duration / count for j in range(count))


def task_motion(config, task: TrialTask, time):
    """(q2^d, q2dot^d, q2ddot^d) (rad) of `task` at `time`: the path from the trajectory
    section's start through the via-points to the goal (core.trajectory.segment_profile)."""
    poses = [np.radians(config.trajectory.q2_initial_deg)]
    poses += [np.radians(via) for via in task.via_deg] + [np.radians(task.goal_deg)]
    steps = [b - a for a, b in zip(poses[:-1], poses[1:])]
    return segment_profile(time, poses[0], steps, segment_starts(config), task.alpha)


def task_force(config, task: TrialTask, time) -> np.ndarray:
    """lambda^d of `task` at `time`: one exponential from trajectory.lambda_initial."""
    start = np.asarray(config.trajectory.lambda_initial, float)
    step = np.asarray(task.lambda_final, float) - start
    return segment_profile(time, start, [step], (0.0,), task.alpha)[0]


def _plan_key(config) -> str:
    """What a plan depends on: the tasks, the trajectory section, the trials and their length,
    the system and the paper's parameter tables; not the law (every law draws the same)."""
    parts = (
        config.tasks,
        config.trajectory,
        config.trials,
        config.simulation.trial_duration,
        config.system,
        config.plant_parameters,
        config.controller_parameters,
    )
    return repr(parts)


def task_plan(config, team=None) -> TaskPlan:
    """The plan of a posed config's trials (computed once per plan key in a process;
    `team`: the config's, when the caller has it). ConfigError when a task has no feasible
    draw. mm_drake.config.resolve draws it for a config: read it there (resolve(c).tasks),
    where the task's poses are set."""
    key = _plan_key(config)
    if key not in _PLANS:
        if len(_PLANS) > 256:
            _PLANS.clear()
        _PLANS[key] = _make_plan(config, config.team() if team is None else team)
    return _PLANS[key]


def check_tasks(config, team) -> None:
    """The fields of a family's tasks section: ranges low <= high, goals_deg in whole poses,
    fewer held-out trials than trials (ConfigError naming the field). A feasible draw for every
    task is checked where the plan is drawn (task_plan, in mm_drake.config.resolve)."""
    s, k = config.tasks, team.sizes.independent
    for name in ("goal_offset_deg", "via_offset_deg", "alpha_scale", "lambda_scale", "payload_kg"):
        low, high = getattr(s, name)
        if low > high:
            raise ConfigError(
                f"tasks.{name}: [low, high] with low <= high, got [{low:g}, {high:g}]"
            )
    if len(s.goals_deg) % k:
        raise ConfigError(
            f"tasks.goals_deg: poses of {k} values each (the team's independent joints), "
            f"got {len(s.goals_deg)} values"
        )
    if s.held_out >= config.trials:
        raise ConfigError(
            f"tasks.held_out: must be below trials ({config.trials}): the trials before it "
            f"train, got {s.held_out}"
        )


def _make_plan(config, team) -> TaskPlan:
    trials, s = config.trials, config.tasks
    if s.kind == "fixed":
        task = fixed_task(config)
        return TaskPlan(
            ("fixed",) * trials,
            (1,) * trials,
            (task,) * trials,
            (0.0,) * trials,
            tuple((reason, 0) for reason in REJECTIONS),
        )
    rejected = dict.fromkeys(REJECTIONS, 0)
    checker = _Checker.of(config, team)
    training = trials - s.held_out
    count = s.train_tasks or training
    drawn = [_draw(config, checker, "train", n, rejected) for n in range(1, count + 1)]
    held = [_draw(config, checker, "held_out", n, rejected) for n in range(1, s.held_out + 1)]
    phases = ("train",) * training + ("held_out",) * s.held_out
    numbers = tuple((p % count) + 1 for p in range(training)) + tuple(range(1, s.held_out + 1))
    tasks = tuple(drawn[(p % count)] for p in range(training)) + tuple(held)
    distances = (0.0,) * training + tuple(task_distances(drawn, held))
    return TaskPlan(phases, numbers, tasks, distances, tuple(rejected.items()))


def task_distances(training, held) -> list[float]:
    """Each held-out task's distance from the training tasks: the Euclidean distance to the
    nearest training task over the features (TrialTask.features), each feature divided by its
    spread (standard deviation) over the training tasks (features that do not vary in training
    are measured in their own units), over the square root of the number of features."""
    if not held:
        return []
    train = np.array([task.features() for task in training])
    spread = train.std(axis=0)
    spread = np.where(spread > 1e-12, spread, 1.0)
    out = []
    for task in held:
        gaps = (train - task.features()) / spread
        out.append(float(np.sqrt((gaps**2).sum(axis=1)).min() / math.sqrt(train.shape[1])))
    return out


def _draw(config, checker, phase: str, number: int, rejected: dict) -> TrialTask:
    s, t, team = config.tasks, config.trajectory, checker.team
    widen = s.held_out_widen if phase == "held_out" else 1.0
    rng = np.random.default_rng([s.seed, PHASES.index(phase), number])
    k = team.sizes.independent
    goals = np.reshape(s.goals_deg, (-1, k)) if s.goals_deg else np.array([t.q2_final_deg])
    start = np.asarray(t.q2_initial_deg, float)
    last = ""
    for _ in range(s.attempts):
        base = goals[rng.integers(len(goals))]
        goal = base + _uniform(rng, s.goal_offset_deg, widen, k)
        vias = tuple(
            tuple(
                float(x)
                for x in start
                + (i / (s.via_points + 1)) * (goal - start)
                + _uniform(rng, s.via_offset_deg, widen, k)
            )
            for i in range(1, s.via_points + 1)
        )
        low, high = s.alpha_scale
        middle, ratio = math.sqrt(low * high), math.sqrt(high / low) ** widen
        alpha = t.alpha * math.exp(rng.uniform(math.log(middle / ratio), math.log(middle * ratio)))
        scale = float(_uniform(rng, s.lambda_scale, widen, 1)[0])
        payload = max(0.0, float(_uniform(rng, s.payload_kg, widen, 1)[0]))
        task = TrialTask(
            tuple(float(x) for x in goal),
            vias,
            float(alpha),
            tuple(float(scale * x) for x in t.lambda_final),
            payload,
        )
        reason, last = _infeasible(config, checker, task)
        if reason is None:
            return task
        rejected[reason] += 1
    counts = ", ".join(f"{r} {c}" for r, c in rejected.items() if c)
    raise ConfigError(
        f"tasks: no feasible draw for {phase.replace('_', '-')} task {number} in "
        f"{s.attempts} attempts (tasks.attempts; refused so far: {counts}); the last: {last}; "
        "narrow the ranges (tasks.goal_offset_deg, via_offset_deg, payload_kg, lambda_scale)"
    )


def _uniform(rng, bounds, widen: float, count: int) -> np.ndarray:
    low, high = bounds
    middle, half = 0.5 * (low + high), 0.5 * (high - low) * widen
    return rng.uniform(middle - half, middle + half, count)


class _Checker(NamedTuple):
    """What every draw of a plan is checked against, computed once per plan: the team, the
    controller's model of it (the nominal parameters, whatever the law's controller_model: the
    tasks a family draws are the same for every law and for the uncompensated loop they are
    measured against), the effort limits (None where the model files give none) and the two
    singular-pose floors, tasks.singular_margin times the trajectory section's own task's."""

    team: object
    model: object
    params: np.ndarray
    limits: np.ndarray | None
    chain_floor: float  # the smallest singular value of J1
    model_floor: float  # the least |eigenvalue| of the controller's M~

    @classmethod
    def of(cls, config, team):
        model = team.with_tables(
            config.plant_parameters.build(), config.controller_parameters.build()
        )
        params = model.nominal_parameters
        poses = team.poses_along(_path(config, fixed_task(config))[1])
        margin = config.tasks.singular_margin
        return cls(
            team,
            model,
            params,
            _effort_limits(team),
            margin * min(_smallest_singular_value(team, q) for q in poses),
            margin * min(float(np.abs(_model_eigenvalues(model, q, params)).min()) for q in poses),
        )


def _path(config, task: TrialTask):
    """(times, q2 along the task's path): PATH_SAMPLES over the trial."""
    times = np.linspace(0.0, config.simulation.trial_duration, PATH_SAMPLES)
    return times, [task_motion(config, task, time)[0] for time in times]


def _poses(team, path) -> list[np.ndarray]:
    """Each q2 of `path` closed (the team's check_pose, each from the pose before: reach,
    singular poses, joint limits), in one pass; PoseError at the first that cannot be taken."""
    poses, guess = [], team.start
    for q2 in path:
        guess = team.check_pose(q2, guess)
        poses.append(guess)
    return poses


def _infeasible(config, checker: _Checker, task: TrialTask):
    """(reason, message) of a task that cannot be run, (None, '') of one that can."""
    from ..paper.kinematics import PoseError

    team, margin = checker.team, config.tasks.singular_margin
    times, path = _path(config, task)
    try:
        poses = _poses(team, [*path, np.radians(task.goal_deg)])[:-1]
    except PoseError as error:
        text = str(error)
        if "outside its limits" in text:
            return "joint_limits", text
        return ("singular" if "singular" in text else "unreachable"), text
    smallest = min(_smallest_singular_value(team, q) for q in poses)
    if smallest < checker.chain_floor:
        return "singular", (
            f"the path comes within {smallest:.3g} of a singular pose (the smallest singular "
            f"value of the dependent joints' block J1), below tasks.singular_margin "
            f"{margin:g} x the trajectory section's own, {checker.chain_floor:.3g}"
        )
    spectra = np.array([_model_eigenvalues(checker.model, q, checker.params) for q in poses])
    signs = (spectra < 0).sum(axis=1)
    least = float(np.abs(spectra).min())
    if (signs != signs[0]).any():
        return "nominal_singular", (
            "along the path the controller's model M~ (eq. 3, the parameters the controller "
            "believes) changes its number of negative eigenvalues: it passes a singular pose, "
            "where eq. 7's Delta_v = M~^-1 [...] is unbounded"
        )
    if least < checker.model_floor:
        return "nominal_singular", (
            f"along the path the controller's model M~ (eq. 3) has an eigenvalue of magnitude "
            f"{least:.3g}, below tasks.singular_margin {margin:g} x the trajectory section's "
            f"own task's least, {checker.model_floor:.3g}"
        )
    if checker.limits is None:
        return None, ""
    params = team.parameters(payload=task.payload)
    zero = np.zeros(team.sizes.joints)
    for time, q in zip(times[::5], poses[::5]):
        _, h, _, J, _ = team.terms(q, zero, params)
        torque = np.abs(h + J.T @ task_force(config, task, time))
        over = np.flatnonzero(torque > checker.limits)
        if over.size:
            j = over[0]
            return "effort_limits", (
                f"at t = {time:.2f} s joint {team.joint_names[j]} holds {torque[j]:.3g} N m, "
                f"over its effort limit {checker.limits[j]:.3g} N m"
            )
    return None, ""


def _smallest_singular_value(team, q) -> float:
    _, J = team.residual_and_jacobian(q)
    return float(np.linalg.svd(J[:, list(team.dependent)], compute_uv=False).min())


def _model_eigenvalues(model, q, params) -> np.ndarray:
    """The eigenvalues of eq. 3's M~ (n x n, x order; symmetric) of `params` at q."""
    M = model.manifold_model(q, np.zeros(model.sizes.independent), params)[0]
    return np.linalg.eigvalsh(0.5 * (M + M.T))


def _effort_limits(team):
    """The team's effort limits (N m per joint) where its model files give any, else None."""
    if getattr(team, "model", None) is None or getattr(team, "description", None) is None:
        return None
    from ..teams.limits import joint_limits

    efforts = joint_limits(team)[1]
    return efforts if np.isfinite(efforts).any() else None
