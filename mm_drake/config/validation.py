"""What `Config.validate` checks beyond each field's own `setting(...)`: the lists sized to the
system, the checks of several fields together (`check_consistency`), and the cache of configs
already validated in this process (mm_drake.config.schema); and what mm_drake.config.resolve
does with the team's geometry: the start and end poses set from the object's
(trajectory.object_*: `posed`) and the path and start pose in reach (`check_geometry`)."""

# No `from __future__ import annotations`: Drake's yaml_load_typed reads the field types.
import dataclasses as dc

from pydrake.systems.analysis import GetIntegrationSchemes, SimulatorConfig

from ..core.checks import (
    ConfigError,
    check_number,
)
from ..core.factories import check_factory
from ..paper.table_i import ModelParameters
from .sections import Section, TasksConfig, TrajectoryConfig

# Where each explicit scheme is stable on the negative real axis (|h p| for a pole p): the
# force-sensor pole -(1 + Kf)/tf must lie inside at the fixed step.
REAL_STABILITY_LIMIT = {
    "runge_kutta2": 2.0,
    "runge_kutta3": 2.51,
    "runge_kutta5": 3.3,
    "explicit_euler": 2.0,
    "semi_explicit_euler": 2.0,
}


# The configs validated in this process: (id of the team, snapshot) -> the team (kept alive, so
# that its id stays its own). Config.validate checks a config once.
VALIDATED: dict = {}
# The desired paths found in reach: (id of the team, q2 start, q2 end, alpha) -> the team.
PATHS_IN_REACH: dict = {}
CACHE_SIZE = 4096


def remember(cache: dict, key, team) -> None:
    if len(cache) >= CACHE_SIZE:
        cache.clear()
    cache[key] = team


def snapshot(value):
    """Every field's value (and its type) as nested tuples: equal for configs that validate
    alike, changed by any change of a field, a list entry or the SimulatorConfig."""
    if isinstance(value, Section):
        return tuple(snapshot(getattr(value, field.name)) for field in dc.fields(value))
    if isinstance(value, SimulatorConfig):
        return tuple(snapshot(getattr(value, field.name)) for field in value.__fields__)
    if isinstance(value, list):
        return ("list", *(snapshot(entry) for entry in value))
    if isinstance(value, dict):
        return ("dict", *((key, snapshot(entry)) for key, entry in value.items()))
    return (type(value), value)


def sized(section, sizes: dict):
    """`section` with each list of zeros (none, the default) of another size than its
    `setting(size=...)` as zeros of that size (a new section; `section` is not changed)."""
    changes = {}
    for field in dc.fields(section):
        value = getattr(section, field.name)
        if isinstance(value, Section):
            resized = sized(value, sizes)
            if resized is not value:
                changes[field.name] = resized
            continue
        size = field.metadata.get("size")
        size = sizes[size] if isinstance(size, str) else size
        if (
            isinstance(value, list)
            and size is not None
            and value
            and len(value) != size
            and not any(value)
            and field.default_factory is not dc.MISSING
            and not any(field.default_factory())
        ):
            changes[field.name] = [0.0] * size
    return dc.replace(section, **changes) if changes else section


OBJECT_POSES = ("object_initial", "object_final")  # trajectory.<name>_xyz / _rpy_deg


def check_object_poses(c, team) -> None:
    """The fields of the task stated as the object's poses (trajectory.object_initial_* /
    object_final_*): 3 numbers or none each, an orientation only with its position, a spatial
    team, and q2_initial_deg sized where no start pose is given. The poses are solved in
    `posed` (mm_drake.config.resolve)."""
    t = c.trajectory
    given = [name for name in OBJECT_POSES if getattr(t, f"{name}_xyz")]
    for name in OBJECT_POSES:
        for part in ("xyz", "rpy_deg"):
            field, value = f"trajectory.{name}_{part}", getattr(t, f"{name}_{part}")
            if value and len(value) != 3:
                raise ConfigError(
                    f"{field}: must have 3 values or none, got {len(value)} ({value!r})"
                )
            for index, entry in enumerate(value):
                check_number(f"{field}[{index}]", entry)
        if getattr(t, f"{name}_rpy_deg") and name not in given:
            raise ConfigError(
                f"trajectory.{name}_rpy_deg: given without trajectory.{name}_xyz (the object's "
                "position); give both or neither"
            )
    if not given:
        return
    if team.dimension != 3:
        raise ConfigError(
            f"trajectory.{given[0]}_xyz: the object's pose sets q2 for spatial teams only; "
            f"system {c.system!r} is planar: give trajectory.q2_initial_deg / q2_final_deg"
        )
    count = team.sizes.independent
    if "object_initial" not in given and len(t.q2_initial_deg) != count:
        raise ConfigError(
            f"trajectory.q2_initial_deg: must have {count} values, got {len(t.q2_initial_deg)} "
            f"({t.q2_initial_deg!r}), or give trajectory.object_initial_xyz"
        )


def posed(c, team):
    """`c` (validated: check_object_poses has passed) with q2_initial_deg / q2_final_deg set
    from trajectory.object_initial_* / object_final_* where given (the closed poses solved by
    mm_drake.teams.start_pose.task_q2; a new config), else `c` itself."""
    t = c.trajectory
    given = [name for name in OBJECT_POSES if getattr(t, f"{name}_xyz")]
    if not given:
        return c
    import numpy as np

    from ..paper.kinematics import PoseError
    from ..teams.spatial_description import PoseDescription
    from ..teams.start_pose import task_q2

    poses = {
        name: PoseDescription(
            xyz=list(getattr(t, f"{name}_xyz")),
            rpy_deg=list(getattr(t, f"{name}_rpy_deg") or [0.0, 0.0, 0.0]),
        )
        for name in given
    }
    try:
        start, end = task_q2(
            team,
            poses.get("object_initial"),
            poses.get("object_final"),
            np.radians(t.q2_initial_deg),
        )
    except PoseError as error:
        which = "object_final" if "the end pose" in str(error) else "object_initial"
        raise ConfigError(f"trajectory.{which}_xyz: {error}") from None
    changes = {"q2_initial_deg": [float(x) for x in np.degrees(start)]}
    if end is not None:
        changes["q2_final_deg"] = [float(x) for x in np.degrees(end)]
    return dc.replace(c, trajectory=dc.replace(t, **changes))


def check_fields(section, prefix: str, sizes: dict) -> None:
    """Each field against its `setting(...)` declaration; sections recursively."""
    for field in dc.fields(section):
        name, value, meta = f"{prefix}{field.name}", getattr(section, field.name), field.metadata
        if dc.is_dataclass(value):
            check_fields(value, name + ".", sizes)
            continue
        if isinstance(value, dict):
            for key, entry in value.items():
                check_number(f"{name}.{key}", entry)
            continue
        if meta.get("choices") and value not in meta["choices"]:
            raise ConfigError(f"{name}: must be one of {', '.join(meta['choices'])}, got {value!r}")
        bounds = {k: meta.get(k) for k in ("low", "high", "low_open", "high_open")}
        if isinstance(value, list):
            size = meta.get("size")
            size = sizes[size] if isinstance(size, str) else size
            if size is not None and len(value) != size:
                raise ConfigError(f"{name}: must have {size} values, got {len(value)} ({value!r})")
            if bounds["low"] is not None or bounds["high"] is not None:
                for index, entry in enumerate(value):
                    check_number(f"{name}[{index}]", entry, **bounds)
        elif (
            isinstance(value, (int, float))
            and not isinstance(value, bool)
            and (bounds["low"] is not None or bounds["high"] is not None)
        ):
            check_number(name, value, **bounds)


def check_consistency(c, team) -> None:
    """The checks that involve more than one field."""
    for section in ("plant_parameters", "controller_parameters"):
        p = getattr(c, section)
        try:
            ModelParameters.from_lists(p.three_link, p.two_link)
        except (TypeError, ValueError) as error:
            raise ConfigError(f"{section}.{error}") from None
        if team.name != "paper" and p != _default(c, section):
            raise ConfigError(
                f"{section}: sets the paper's Table I values, which system "
                f"{c.system!r} does not use (its description holds its true and "
                "nominal values; controller_model: exact gives the controller "
                "the true ones)"
            )
    check_object_poses(c, team)
    if c.tasks.kind == "family":
        from .tasks import check_tasks

        check_tasks(c, team)
    elif dc.replace(c.tasks, seed=0) != TasksConfig():  # the seed may be set (--seed sets it)
        raise ConfigError(
            "tasks.kind: 'fixed' runs the trajectory section's task in every trial; the other "
            "tasks fields need tasks.kind: family"
        )
    _check_simulator(c)
    _check_sensor_stability(c)
    from .loop import check_loop

    check_loop(c, team)
    n = c.network
    if n.enabled and c.estimator.kind == "exact" and n.acceleration_input == "estimated":
        raise ConfigError(
            "estimator.kind: 'exact' feeds the true acceleration to the network, an "
            "algebraic loop through v; allowed with network.enabled: false or "
            "network.acceleration_input: desired"
        )
    layers = len(n.hidden_sizes) + 1
    if n.layer_rates and len(n.layer_rates) != layers:
        raise ConfigError(
            f"network.layer_rates: must be empty or have {layers} values (one per "
            f"layer of network.hidden_sizes {n.hidden_sizes} and the output "
            f"layer), got {len(n.layer_rates)} ({n.layer_rates!r})"
        )
    b = c.baseline
    if b.kind != "none" and n.enabled:
        raise ConfigError(
            f"baseline.kind: {b.kind!r} replaces the network; set network.enabled: false"
        )
    if b.kind != "none" and c.estimator.kind == "exact":
        raise ConfigError(
            "estimator.kind: 'exact' with a compensator closes an algebraic loop; use kalman"
        )
    if b.kind == "custom":
        check_factory(b.factory)
    else:
        if b.factory:
            raise ConfigError(
                f"baseline.factory: only used with baseline.kind: custom (kind is "
                f"{b.kind!r}), got {b.factory!r}"
            )
        if b.parameters:
            raise ConfigError(
                f"baseline.parameters: only used with baseline.kind: custom (kind "
                f"is {b.kind!r}), got {b.parameters!r}"
            )
    sc = c.scenario
    if sc.noise_lambda > 0 and c.force_sensor.time_constant == 0 and not c.loop.sampled:
        raise ConfigError(
            "scenario.noise_lambda: force noise enters through the force sensor; "
            "set force_sensor.time_constant > 0 (e.g. 0.03)"
        )
    s = c.simulation
    if s.publish_period > s.trial_duration:
        raise ConfigError(
            f"simulation.publish_period: must be in (0, {s.trial_duration:g}] "
            f"(simulation.trial_duration), got {s.publish_period!r}"
        )


def check_geometry(c, team) -> None:
    """The checks of a posed config (`posed`) on the team's geometry: the desired path in reach
    and away from singular poses, the start pose with scenario.initial_offset_deg in reach
    (mm_drake.config.resolve; the task family's draws are checked as they are drawn)."""
    _check_path_reachable(c.trajectory, team)
    start = [a + b for a, b in zip(c.trajectory.q2_initial_deg, c.scenario.initial_offset_deg)]
    _check_pose("scenario.initial_offset_deg", start, team)


def _check_simulator(c) -> None:
    s = c.simulation.simulator
    name = "simulation.simulator"
    schemes = GetIntegrationSchemes()
    if s.integration_scheme not in schemes:
        raise ConfigError(
            f"simulation.integration_scheme ({name}.integration_scheme): must be "
            f"one of {', '.join(schemes)}, got {s.integration_scheme!r}"
        )
    check_number(
        "simulation.step (simulation.simulator.max_step_size)",
        s.max_step_size,
        0,
        0.05,
        low_open=True,
    )
    check_number(f"{name}.accuracy", s.accuracy, 0, 1, low_open=True)
    check_number(f"{name}.target_realtime_rate", s.target_realtime_rate, 0)
    if s.start_time != 0:
        raise ConfigError(f"{name}.start_time: every trial starts at 0, got {s.start_time!r}")


def _check_sensor_stability(c) -> None:
    tf, scheme = c.force_sensor.time_constant, c.simulation.integration_scheme
    limit = REAL_STABILITY_LIMIT.get(scheme)
    if tf > 0 and limit is not None:
        smallest = c.simulation.step * (1 + max(c.gains.kf)) / limit
        if tf <= smallest:
            raise ConfigError(
                f"force_sensor.time_constant: must be > {smallest:.4g} s for {scheme} at a "
                f"{c.simulation.step:g} s step (the sensor's pole -(1 + Kf)/tf must lie in the "
                f"integrator's stability region), got {tf!r}"
            )


def _check_pose(name: str, q2_deg, team) -> None:
    import numpy as np

    from ..paper.kinematics import PoseError

    try:
        team.check_pose(np.radians(q2_deg))
    except PoseError as error:
        raise ConfigError(f"{name}: the starting pose {list(q2_deg)} deg: {error}") from None


def _check_path_reachable(t: TrajectoryConfig, team) -> None:
    """Every pose on the desired path must be in reach and away from singular poses."""
    import numpy as np

    from ..core.trajectory import third_order_exponential
    from ..paper.kinematics import PoseError

    key = (id(team), tuple(t.q2_initial_deg), tuple(t.q2_final_deg), t.alpha)
    if PATHS_IN_REACH.get(key) is team:
        return
    start, end = np.radians(t.q2_initial_deg), np.radians(t.q2_final_deg)
    path = [
        third_order_exponential(time, start, end, t.alpha)[0]
        for time in np.linspace(0.0, 10.0 / t.alpha, 201)
    ]
    try:
        team.check_path(path)
    except PoseError as error:
        which = "q2_initial_deg" if getattr(error, "index", None) == 0 else "q2_final_deg"
        raise ConfigError(
            f"trajectory.{which}: the path from {t.q2_initial_deg} to "
            f"{t.q2_final_deg} deg leaves the closed chain's workspace: "
            f"{error}"
        ) from None
    remember(PATHS_IN_REACH, key, team)


def _default(c, section: str):
    """The default of the config's section `section` (its class's own default)."""
    field = next(f for f in dc.fields(c) if f.name == section)
    return field.default_factory()
