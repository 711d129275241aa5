"""The real control loop (the `loop:` section, docs/LOOP.md): bad input named, the sampled
controller evaluated once per sample, the delays' timing, eq. (16) stepped by forward Euler at
the samples, anti-windup, the saturation and its clock, encoders, URDF friction, the sampled
loop tending to the continuous one, resume, and the diagram's blocks."""

import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant

from mm_drake import cli
from mm_drake.config.loop import force_loop_radius, loop_plan
from mm_drake.config.schema import ConfigError, load_config
from mm_drake.experiment.results import read_trials_csv
from mm_drake.studies.run import TrialRunner
from mm_drake.systems.loop import encoder_quantum, quantize
from mm_drake.teams.arm_models import add_arms
from mm_drake.testing.numpy_loop import Network

SHORT = "simulation.trial_duration=0.2"
SAMPLED = ["loop.rate=sampled", "force_sensor.time_constant=0.03"]


def sampled(*more, base="working"):
    return load_config(base, [SHORT, *SAMPLED, *more])


@pytest.mark.parametrize(
    "overrides, field",
    [
        (["loop.period=0"], "loop.period: must be > 0"),
        (["loop.period=-0.001"], "loop.period: must be > 0"),
        (["loop.period=0.5"], "loop.period: must be in (0, 0.2] s"),
        (["loop.measurement_delay=0.0015"], "loop.measurement_delay: must be a whole number"),
        (["loop.actuation_delay=0.0005"], "loop.actuation_delay: must be a whole number"),
        (["loop.actuation_delay=0.3"], "loop.actuation_delay: must be at most"),
        (
            ["loop.saturation=given", "loop.effort_limits=[10, 10, 0, 10, 10]"],
            "loop.effort_limits[2]: must be > 0",
        ),
        (
            ["loop.saturation=given", "loop.effort_limits=[10, 10, -1, 10, 10]"],
            "loop.effort_limits[2]: must be > 0",
        ),
        (
            ["loop.saturation=given", "loop.effort_limits=[10, 10]"],
            "loop.effort_limits: must have 5",
        ),
        (["loop.effort_limits=[1, 1, 1, 1, 1]"], "loop.effort_limits: only used with"),
        (["loop.quantization=encoder", "loop.encoder_counts=0"], "loop.encoder_counts: must be"),
        (["loop.friction_viscous=[1, 0, 0, 0, 0]"], "loop.friction_viscous / friction_coulomb"),
        (["loop.rate=fast"], "loop.rate: must be one of"),
    ],
)
def test_bad_loop_settings_are_refused_in_one_line(overrides, field):
    with pytest.raises(ConfigError, match="^" + re.escape(field)):
        sampled(*overrides)


def test_a_delay_or_a_force_law_setting_needs_a_sampled_loop_or_a_sensor():
    with pytest.raises(ConfigError, match=r"^loop\.measurement_delay: a delay needs a sampled"):
        load_config("working", ["loop.measurement_delay=0.001"])
    with pytest.raises(ConfigError, match=r"^loop\.force_noise: needs the force law"):
        load_config("working", ["loop.force_noise=0.1"])


def test_the_cli_refuses_a_bad_loop_with_exit_2_and_simulates_nothing(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["run", "--config", "working", "--set", "loop.rate=sampled", "--set", "loop.period=0"]
    assert cli.main([*args, "--out", str(out), "--quiet", "--no-figures"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "loop.period" in err[0] and "> 0" in err[0]
    assert not out.exists()


def test_the_sampled_controller_is_evaluated_once_per_sample(monkeypatch):
    """The controller's model (Newton's solve, M, h, the control law) runs once per sample,
    not at each integrator stage: 200 samples in 0.2 s at 1 kHz (and one more at the end's
    logger); the continuous loop evaluates it at every stage (RK3: 3 per 5 ms step)."""
    counts = {}
    for name, config in (("sampled", sampled()), ("continuous", load_config("working", [SHORT]))):
        runner = TrialRunner(config)
        team, real, calls = runner.controller._team, None, []
        real = team.controller_model

        def counted(*args, real=real, calls=calls):
            calls.append(1)
            return real(*args)

        monkeypatch.setattr(team, "controller_model", counted)
        runner.run_trial(1)
        counts[name] = len(calls)
    assert 200 <= counts["sampled"] <= 202
    assert counts["continuous"] >= 3 * 40


def _stepper(config):
    runner = TrialRunner(config)
    runner._reset()
    runner.simulator.Initialize()
    return runner


def _port(runner, system, port):
    sub = runner.diagram.GetSubsystemByName(system)
    return sub.GetOutputPort(port).Eval(sub.GetMyContextFromRoot(runner.context)).copy()


def _input(runner, system, port):
    sub = runner.diagram.GetSubsystemByName(system)
    return sub.GetInputPort(port).Eval(sub.GetMyContextFromRoot(runner.context)).copy()


@pytest.mark.parametrize("measurement, actuation", [(0, 0), (2, 0), (0, 1), (1, 3)])
def test_the_delays_are_whole_samples(measurement, actuation):
    """With period T, a measurement delay of m and an actuation delay of a periods: the
    controller reads over (t_k, t_k+1) the plant's state of t_(k-m), and the plant receives over
    (t_k, t_k+1) the torque the controller computed over (t_(k-a), t_(k-a+1))."""
    T = 0.01
    config = sampled(
        f"loop.period={T}",
        f"loop.measurement_delay={measurement * T}",
        f"loop.actuation_delay={actuation * T}",
        "simulation.publish_period=0.01",
    )
    runner = _stepper(config)
    at_samples, read, commanded, applied = [], [], [], []
    for k in range(12):
        runner.simulator.AdvanceTo(k * T)
        at_samples.append(_port(runner, "plant", "state"))
        runner.simulator.AdvanceTo((k + 0.5) * T)
        read.append(_input(runner, "controller", "state"))
        commanded.append(_port(runner, "controller", "tau"))
        applied.append(_input(runner, "plant", "tau"))
    for k in range(max(measurement, actuation), 12):
        np.testing.assert_array_equal(read[k], at_samples[k - measurement])
        np.testing.assert_array_equal(applied[k], commanded[k - actuation])
    # and not a sample earlier or later: the state moves from sample to sample
    assert not np.array_equal(read[6], at_samples[6 - measurement - 1])
    assert not np.array_equal(read[6], at_samples[6 - measurement + 1])


def test_eq16_is_stepped_by_forward_euler_at_the_samples():
    """Theta_(k+1) = Theta_k + T rate(Theta_k, Z_k, Delta_v_k) with every value as held over
    sample k's interval; the rate from the tests' own numpy network (mm_drake.testing), and the
    trial's last update applied at its end."""
    T = 0.002
    config = sampled(f"loop.period={T}", "simulation.trial_duration=0.04")
    n = config.network
    net = Network(
        (6, *n.hidden_sizes, 5),
        [n.hidden_scale] * len(n.hidden_sizes) + [np.asarray(n.output_scale, float)],
        n.biases,
    )
    runner = _stepper(config)
    comp = runner.compensator
    context = comp.GetMyContextFromRoot(runner.context)
    steps = int(round(0.04 / T))
    weights, predicted = [], []
    for k in range(steps):
        runner.simulator.AdvanceTo((k + 0.5) * T)
        theta = runner.weights()
        v, trace = net.forward(theta, comp.inputs(context))
        np.testing.assert_allclose(comp.GetOutputPort("v").Eval(context), v, rtol=1e-12)
        dv = comp.GetInputPort("delta_v").Eval(context)
        weights.append(theta)
        predicted.append(theta + T * net.weight_rate(theta, trace, dv, n.learning_rate))
    runner.simulator.AdvanceTo(0.04)
    comp.end_trial(comp.GetMyMutableContextFromRoot(runner.context), None, None)
    weights.append(runner.weights())
    moved = [np.abs(weights[k + 1] - weights[k]).max() > 0 for k in range(steps)]
    assert all(moved[1:])  # (at t = 0 the loop has no error: Delta_v = 0)
    for k in range(steps):
        np.testing.assert_allclose(weights[k + 1], predicted[k], rtol=1e-12, atol=1e-15)


def test_anti_windup_freezes_learning_while_a_joint_is_at_its_limit():
    """Limits far below what the task needs: every joint saturates for the whole trial; with
    anti_windup freeze the weights do not move, with none they learn on; the clock of each
    joint at its limit reads the whole trial."""
    tiny = ["loop.saturation=given", "loop.effort_limits=[0.01, 0.01, 0.01, 0.01, 0.01]"]
    frozen = TrialRunner(sampled(*tiny))
    start = frozen.weights().copy()
    log = frozen.run_trial(1)
    assert np.array_equal(frozen.weights(), start)
    # from the first samples on (at the start the task asks for no torque)
    assert np.all((log.time_at_limit > 0.19) & (log.time_at_limit <= 0.2 + 1e-12))
    assert log.metrics()["time_at_limit"] == log.time_at_limit.max()
    assert np.abs(log.tau).max() > 0.01  # the command; the motors gave at most 0.01
    free = TrialRunner(sampled(*tiny, "loop.anti_windup=none"))
    free.run_trial(1)
    assert np.abs(free.weights() - start).max() > 1e-4


def test_a_joint_that_never_saturates_spends_no_time_at_its_limit():
    runner = TrialRunner(
        sampled("loop.saturation=given", "loop.effort_limits=[1e4, 1e4, 1e4, 1e4, 1e4]")
    )
    log = runner.run_trial(1)
    assert log.metrics()["time_at_limit"] == 0.0 and not np.any(log.time_at_limit)


def test_the_encoders_round_q_to_whole_counts_and_pass_qdot():
    q = np.array([0.1, -2.0, 3.0])
    quantum = encoder_quantum(2**17)
    out = quantize(q, quantum)
    counts = out / quantum
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-9)
    assert np.abs(out - q).max() <= quantum / 2
    runner = _stepper(sampled("loop.quantization=encoder", "loop.encoder_counts=64"))
    runner.simulator.AdvanceTo(0.0105)
    read, true = _input(runner, "controller", "state"), _port(runner, "plant", "state")
    counts = read[:5] / encoder_quantum(64)
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-9)
    assert np.abs(read[:5] - true[:5]).max() < encoder_quantum(64)  # within a count of now
    assert not np.array_equal(read[5:], np.zeros(5))


def test_urdf_friction_is_drakes_parsed_damping_and_the_files_friction():
    """For a URDF team loop.friction urdf gives each joint's <dynamics damping> (read by Drake's
    parser: the joints' default_damping) and <dynamics friction> (read from the file here)."""
    config = load_config("baxter", [*SAMPLED, "loop.friction=urdf"])
    team = config.team()
    plan = loop_plan(config, team)
    parsed = add_arms(MultibodyPlant(0.0), None, team.description)  # the team's own zeroes it
    damping = [j.default_damping() for arm in parsed for j in arm.joints]
    np.testing.assert_array_equal(plan.viscous, damping)
    assert np.all(plan.viscous > 0)
    d, coulomb = team.description, []
    for arm, model in zip(d.arms, team.model.arms):
        joints = {j.get("name"): j for j in ET.parse(d.model_path(arm)).getroot().iter("joint")}
        for joint in model.joints:
            dynamics = joints[joint.name()].find("dynamics")
            coulomb.append(float(dynamics.get("friction", 0)) if dynamics is not None else 0.0)
    np.testing.assert_array_equal(plan.coulomb, coulomb)


def test_friction_in_the_plant_is_an_unmodelled_load_the_controller_never_sees():
    """Given viscous friction changes the motion (the plant), not the controller's model."""
    plain = TrialRunner(sampled()).run_trial(1)
    rubbed = TrialRunner(
        sampled("loop.friction=given", "loop.friction_viscous=[2, 2, 2, 2, 2]")
    ).run_trial(1)
    assert np.abs(rubbed.state - plain.state).max() > 1e-4
    assert rubbed.metrics()["mu"] > plain.metrics()["mu"]


def test_the_sampled_loop_tends_to_the_continuous_one_as_the_period_shrinks():
    """mu of trial 1 against the continuous loop with the same sensor (explicit force law):
    the gap falls with the period, about in proportion (forward Euler and the holds are first
    order)."""
    base = ["simulation.trial_duration=1", "force_sensor.time_constant=0.03"]
    continuous = TrialRunner(load_config("working", base)).run_trial(1).metrics()["mu"]
    gaps = []
    for period in (0.004, 0.002, 0.001):
        config = load_config("working", [*base, "loop.rate=sampled", f"loop.period={period}"])
        gaps.append(abs(TrialRunner(config).run_trial(1).metrics()["mu"] - continuous))
    assert gaps[0] > gaps[1] > gaps[2] > 0
    assert 1.5 < gaps[0] / gaps[1] < 3 and 1.5 < gaps[1] / gaps[2] < 3


def test_the_force_loop_radius_predicts_the_sampled_force_loops_stability():
    """The linear model of the sampled force loop (mm_drake.config.loop.force_loop_radius):
    with no sensor filter the radius is Kf (Kf < 1 runs; Kf >= 1 is refused in one line,
    whatever the delay); with the 30 ms sensor, stable at 1 ms of delay, unstable at 20 ms, and
    a run agrees on both sides."""
    stable = sampled("force_sensor.time_constant=0", "gains.kf=[0.5, 0.5, 0.5]")
    assert force_loop_radius(stable) == pytest.approx(0.5)
    assert np.isfinite(TrialRunner(stable).run_trial(1).metrics()["mu"])
    with pytest.raises(ConfigError, match=r"^force_sensor\.time_constant: .* Kf >= 1"):
        sampled("force_sensor.time_constant=0", "gains.kf=[1.5, 1.5, 1.5]")
    short = sampled("simulation.trial_duration=0.5", "loop.actuation_delay=0.001")
    long = sampled("simulation.trial_duration=0.5", "loop.actuation_delay=0.02")
    assert force_loop_radius(short) < 1 < force_loop_radius(long)
    assert np.isfinite(TrialRunner(short).run_trial(1).metrics()["mu"])
    with pytest.raises(Exception, match="trial 1"):
        TrialRunner(long).run_trial(1)


def test_a_sampled_run_resumes_identically(tmp_path):
    args = ["run", "--config", "working", "--set", SHORT, "--quiet", "--no-figures"]
    for setting in (*SAMPLED, "loop.actuation_delay=0.002", "loop.quantization=encoder"):
        args += ["--set", setting]
    assert cli.main([*args, "--trials", "3", "--out", str(tmp_path / "whole")]) == 0
    assert cli.main([*args, "--trials", "2", "--out", str(tmp_path / "parts")]) == 0
    assert cli.main([*args, "--trials", "3", "--out", str(tmp_path / "parts"), "--resume"]) == 0

    def rows(name):
        return [
            {k: v for k, v in r.items() if k != "wall_time"}
            for r in read_trials_csv(tmp_path / name / "trials.csv")
        ]

    assert rows("whole") == rows("parts")


def test_the_diagram_shows_the_hold_delay_and_saturation_blocks(tmp_path):
    config = sampled(
        "loop.measurement_delay=0.002",
        "loop.actuation_delay=0.002",
        "loop.saturation=given",
        "loop.effort_limits=[50, 50, 50, 50, 50]",
        "loop.quantization=encoder",
    )
    names = {s.get_name() for s in TrialRunner(config).diagram.GetSystems()}
    for name in (
        "delay_state",
        "delay_lambda",
        "hold_reference",
        "actuation_delay",
        "saturation",
        "effort_monitor",
        "time_at_limit",
        "encoders",
    ):
        assert name in names
    plain = {
        s.get_name() for s in TrialRunner(load_config("working", [SHORT])).diagram.GetSystems()
    }
    assert not {n for n in plain if n.startswith(("hold_", "delay_", "saturation"))}


def test_a_saturating_run_records_the_time_at_the_limits_in_rows_claims_and_figures(tmp_path):
    out = tmp_path / "run"
    args = ["run", "--config", "working", "--set", SHORT, "--quiet", "--out", str(out)]
    for setting in (*SAMPLED, "loop.saturation=given", "loop.effort_limits=[40, 40, 40, 40, 0.5]"):
        args += ["--set", setting]
    assert cli.main([*args, "--trials", "2", "--no-animation"]) == 0
    rows = read_trials_csv(out / "trials.csv")
    assert [k for k in rows[0] if k.startswith("time_at_limit")] == [
        "time_at_limit",
        *(f"time_at_limit_j{j}" for j in range(1, 6)),
    ]
    for r in rows:
        assert r["time_at_limit"] == max(r[f"time_at_limit_j{j}"] for j in range(1, 6))
        assert r["time_at_limit_j5"] > 0 and r["time_at_limit_j2"] == 0
    claims = (out / "claims.md").read_text()
    assert (
        "Effort limits: the torques stay within the motors' limits: fails (2 of 2 trials" in claims
    )
    assert (out / "figures" / "time_at_limit.png").exists()
    assert cli.main([*args, "--trials", "3", "--resume", "--no-figures"]) == 0
    assert len(read_trials_csv(out / "trials.csv")) == 3
    plain = tmp_path / "plain"
    plain_args = ["run", "--config", "working", "--set", SHORT, "--quiet", "--no-figures"]
    assert cli.main([*plain_args, "--out", str(plain), "--trials", "1"]) == 0
    assert "time_at_limit" not in read_trials_csv(plain / "trials.csv")[0]
    assert "Effort limits" not in (plain / "claims.md").read_text()


@pytest.mark.parametrize("name", ["ur5-pair", "panda-pair", "baxter"])
def test_the_real_robot_configs_ship_the_real_loop_and_ideal_loop_sets_it_back(name):
    from mm_drake.config.scenarios import scenario_overrides

    shipped = load_config(name)
    assert shipped.loop == load_config(name, scenario_overrides("real-loop")).loop
    assert shipped.force_sensor == load_config(name, scenario_overrides("real-loop")).force_sensor
    ideal = load_config(name, scenario_overrides("ideal-loop"))
    plan = loop_plan(ideal)
    assert plan.period == 0 and plan.measurement_steps == plan.actuation_steps == 0
    assert plan.effort_limits is None and plan.counts == 0 and plan.force_noise == 0
    assert not plan.viscous.any() and not plan.coulomb.any()
    assert ideal.force_sensor.time_constant == 0
    assert loop_plan(shipped).effort_limits is not None  # its URDF's limits
    assert load_config("paper").loop.rate == "continuous"  # the paper's stays literal


def test_the_delay_study_names_where_the_loop_breaks(tmp_path, capsys):
    """A sweep over the actuation delay: 1 ms learns on, 20 ms diverges (the run's status and
    its log kept, never a traceback), as the force loop's linear model says; the table and the
    figure come from the sweep's directory."""
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(
        "trials: 2\nworkers: 1\nvariants:\n  - name: pair\n    config: working\n"
        '    set: ["simulation.trial_duration=1", "loop.rate=sampled", '
        '"force_sensor.time_constant=0.03"]\n'
        "    grid:\n      loop.actuation_delay: [0.02, 0.001]\nscenarios: [ideal]\n"
    )
    out = tmp_path / "out"
    assert cli.main(["sweep", str(sweep), "--out", str(out)]) == 0
    assert (out / "figures" / "delay_study.png").exists()
    capsys.readouterr()
    assert cli.main(["table", "delay", str(out)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()[2:]
    assert len(lines) == 2
    short, long = ([c.strip() for c in line.split("|")[1:-1]] for line in lines)
    assert short[1] == "1" and float(short[2]) < 1 and short[3] == "2" and short[8] == "done"
    assert long[1] == "20" and float(long[2]) > 1 and long[8].startswith("diverged at trial 1")
    assert short[7] == long[7] == "-"  # no saturation in this loop
    assert any((out / "tasks" / "pair@ideal__actuation_delay=0.02" / "logs").glob("diverged_*"))


def test_the_digital_estimator_is_the_kalman_filter_held_over_each_sample():
    """discretize against the eigen-decomposition of A (a diagonalizable filter): exp(A T)
    and the held input's integral A^-1 (exp(A T) - I) B."""
    from mm_drake.systems.estimator import discretize, estimator_matrices

    A, B, _, _ = estimator_matrices(40.0)
    for T in (0.001, 0.01, 0.2):
        Ad, Bd = discretize(A, B, T)
        w, V = np.linalg.eig(A)
        want = (V @ np.diag(np.exp(w * T)) @ np.linalg.inv(V)).real
        np.testing.assert_allclose(Ad, want, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(Bd, np.linalg.solve(A, (want - np.eye(len(A))) @ B), atol=1e-10)
