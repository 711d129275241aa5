"""The paper's claims, measured on a results directory (section 5 and 6).

Each verdict is a stated, falsifiable criterion; its thresholds come from the run's config or
are the named constants below, each with its source:

- Theorem 1 (all signals bounded, BIBO): every asked trial finished (the simulator's monitor
  stops a trial on NaN, a signal over `simulation.signal_bound` or a constraint residual over
  `simulation.residual_bound`), the peak constraint residual of every trial is within
  `simulation.residual_bound` and the peak errors are finite. A run with fewer finished trials
  than asked fails (the directory does not say whether a monitor or an interruption stopped it).
- Corollary 3 (weights bounded within a trial): Appendix D's bound. The proof bounds the rate
  of an output-layer weight by |W_ij'| <= lambda_n |Delta_v_i| g_i' |vbar_j| with g_i' <= c_i
  (the output scale) and |vbar_j| <= c_h (the hidden scale; 1 for an output bias), so over a
  trial of T seconds |W_ij(p, T) - W_ij(p, 0)| <= lambda_n c_out c_in sqrt(T) mu_p
  (Cauchy-Schwarz: the integral of |Delta_v_i| is at most sqrt(T) mu_p), with c_out the largest
  output scale and c_in = max(c_h, 1). The proof claims the hidden layers "similarly"; this is
  the only explicit bound it gives, and the CSV records the largest change of any weight, so
  every weight is held to it. Holds when every trial's largest weight change is within its
  trial's bound and every weight norm is finite; n/a without a network.
- Proposition 1 (||dTheta(p+1, xi) - dTheta(p, xi)||_Tinf << 1): relative to the change within
  trial p (`weight_change_ratio`), since Appendix F uses the proposition to replace
  Theta(p+1, xi) - Theta(p, xi) by Theta(p+1, 0) - Theta(p, 0), the change of trial p (in
  absolute terms any change of the paper's 1e-5 weights is << 1). "<<" is read as one order of
  magnitude (MUCH_LESS); between that and LESS (the inequality without "much") it holds
  partly; n/a without the logs of trials 5, 6, 10, 11.
- Theorem 2 (mu_p strictly decreasing until it converges): no rise of mu over the previous
  trial by more than NOISE (relative), and at least one fall by more than NOISE; with neither,
  "fails: mu does not move". n/a with a single trial.
- The conjecture (position and force errors fall): both last / first ratios below 1 - NOISE.
- Transfer (a task family with held-out tasks, config.tasks.held_out): the learned compensation
  transfers when the held-out trials' error, learning frozen, is at most TRANSFER_BOUND of the
  uncompensated loop's on the same tasks (the geometric mean over the held-out trials of
  sqrt(position ratio x force ratio): mm_drake.experiment.transfer, transfer.csv). Fails where
  a held-out trial diverged or the run stopped before them; only for a run with held-out tasks.
"""

from __future__ import annotations

import itertools
import math
import pathlib

import numpy as np

from ..core.metrics import NOISE, mu_rises
from ..experiment.results import Results, ResultsDirectory, ResultsError, load_log, load_results
from ..experiment.transfer import read_transfer_csv, transfer_score

# Proposition 1: "<<" read as at least one order of magnitude smaller (a convention: the paper
# gives no number); below LESS the difference is at least smaller than the change itself.
MUCH_LESS = 0.1
LESS = 1.0

# Transfer: the held-out error at most half the uncompensated loop's (a convention: the paper
# claims no transfer; "at least halves the error on a task it did not train on").
TRANSFER_BOUND = 0.5

# What each kind of compensator learns (the CSV's weight_norm, max_weight_change): (name, entry).
LEARNED = {
    "network": ("Theta", "a weight"),
    "adaptive": ("(V, W)", "a weight"),
    "ilc": ("the ILC table", "an entry"),
    "custom": ("the learned state", "an entry"),
    "none": (None, None),
}


def _mu_falls(mu) -> np.ndarray:
    mu = np.asarray(mu, dtype=float)
    return np.diff(mu) < -NOISE * mu[:-1]


def largest_relative_rise(mu) -> float:
    """max over steps of (mu_{p+1} - mu_p) / mu_p: the largest rise relative to the previous
    mu; 0 when mu never rises (never negative)."""
    mu = [float(x) for x in mu]
    rises = [
        (b - a) / a if a > 0 else (math.inf if b > a else 0.0) for a, b in itertools.pairwise(mu)
    ]
    return max([0.0, *rises])


def weight_change_ratio(results: ResultsDirectory, p: int, required=()) -> float | None:
    """Proposition 1: max over time and weights of |dTheta(p+1, xi) - dTheta(p, xi)|, over
    max |dTheta(p, xi)|, with dTheta(p, xi) = Theta(p, xi) - Theta(p, 0); None without logs.
    ResultsError when a log is damaged or lacks one of the arrays `required`."""
    paths = [results.log_path(p), results.log_path(p + 1)]
    if not all(path.exists() for path in paths):
        return None
    changes = []
    for path in paths:
        log = load_log(path, required)
        if "weights" not in log:
            return None
        weights = log["weights"]
        changes.append(weights - weights[:, :1])
    n = min(c.shape[1] for c in changes)
    scale = np.abs(changes[0][:, :n]).max()
    return float(np.abs(changes[1][:, :n] - changes[0][:, :n]).max() / scale) if scale else None


def weight_change_bound(config, mu: float) -> float:
    """Corollary 3: Appendix D's bound on the change of an output-layer weight within a trial
    with control error mu (the module's docstring derives it)."""
    n = config.network
    return (
        n.learning_rate
        * max(n.output_scale)
        * max(n.hidden_scale, 1.0)
        * math.sqrt(config.simulation.trial_duration)
        * mu
    )


def _peak(values) -> float:
    """The largest value; NaN if any is NaN (Python's max would depend on the order)."""
    return float(np.max(list(values)))


def _ratio(last: float, first: float) -> float | None:
    return last / first if first else None


def _over(change: float, bound: float) -> float:
    """change / bound; 0 / 0 is 0 (nothing changed, nothing allowed) and x / 0 infinite."""
    if bound > 0:
        return change / bound
    return 0.0 if change == 0 else math.inf


def evaluate(results_dir) -> dict:
    """Every claim's measured quantity, from trials.csv, the kept logs and the config."""
    config, rows = load_results(results_dir)
    if not rows:
        raise ResultsError(f"{results_dir}: no finished trial to evaluate")
    results = ResultsDirectory(results_dir)
    mu = np.array([r["mu"] for r in rows])
    first, last = rows[0], rows[-1]
    network = config.network.enabled
    logged = ("weights",) if network else ()  # the network's logs hold its weights
    # Corollary 3: the largest weight change of each trial over its trial's bound, at worst
    over_bound = (
        _peak(_over(r["max_weight_change"], weight_change_bound(config, r["mu"])) for r in rows)
        if network
        else None
    )
    return {
        "trials": len(rows),
        "trials_asked": config.trials,
        "residual_bound": config.simulation.residual_bound,
        "peak_residual": _peak(r["peak_residual"] for r in rows),
        "peak_position_error_deg": _peak(r["peak_position_error_deg"] for r in rows),
        "peak_force_error": _peak(r["peak_force_error"] for r in rows),
        "network": network,
        "learned": LEARNED[config.compensator_kind()],
        "max_weight_norm": _peak(r["weight_norm"] for r in rows),
        "largest_weight_change": _peak(r["max_weight_change"] for r in rows),
        "weight_change_over_bound": over_bound,
        "ratio_5_6": weight_change_ratio(results, 5, logged),
        "ratio_10_11": weight_change_ratio(results, 10, logged),
        "mu_rises_above_noise": int(mu_rises(mu).sum()),
        "mu_falls_above_noise": int(_mu_falls(mu).sum()),
        "largest_mu_rise": largest_relative_rise(mu),
        "mu": {p: float(mu[p - 1]) for p in (1, 2, 5, 10, 50, 100, 150, 200, 250) if p <= len(mu)},
        "mu_ratio": _ratio(float(mu[-1]), float(mu[0])),
        "position_ratio": _ratio(last["position_error"], first["position_error"]),
        "force_ratio": _ratio(last["force_error"], first["force_error"]),
        "wall_time": sum(r["wall_time"] for r in rows),
        "held_out": config.tasks.held_out,
        "transfer": _transfer(results_dir, config),
        "at_limit": _at_limit(rows),
    }


def _at_limit(rows):
    """A saturating real loop's time at the effort limits (trials.csv's time_at_limit
    columns): (trials that reached a limit, the longest time s, its trial, its joint number),
    None for a loop without limits."""
    if "time_at_limit" not in rows[0]:
        return None
    worst = max(rows, key=lambda r: r["time_at_limit"])
    joints = sorted(k for k in worst if k.startswith("time_at_limit_j"))
    joint = max(joints, key=lambda k: worst[k]) if joints else ""
    return (
        sum(1 for r in rows if r["time_at_limit"] > 0),
        worst["time_at_limit"],
        worst["trial"],
        int(joint.removeprefix("time_at_limit_j") or 0),
    )


def _transfer(results_dir, config):
    """(score, held-out trials measured, median distance) from transfer.csv; None without
    held-out tasks or before transfer.csv is written."""
    if not config.tasks.held_out:
        return None
    table = read_transfer_csv(results_dir)
    if table is None:
        return None
    return (
        transfer_score(table),
        len(table),
        float(np.median([r["distance"] for r in table])) if table else math.nan,
    )


def _transfer_verdict(m: dict) -> str:
    if m["transfer"] is None:
        return "fails"  # held-out tasks asked, not measured: the run stopped before them
    score = m["transfer"][0]
    return "holds" if math.isfinite(score) and score <= TRANSFER_BOUND else "fails"


def _theorem_1(m: dict) -> str:
    finite = all(
        math.isfinite(m[k])
        for k in ("peak_residual", "peak_position_error_deg", "peak_force_error")
    )
    bounded = (
        m["trials"] >= m["trials_asked"] and finite and m["peak_residual"] <= m["residual_bound"]
    )
    return "holds" if bounded else "fails"


def _corollary_3(m: dict) -> str:
    if not m["network"]:
        return "n/a"
    within = math.isfinite(m["max_weight_norm"]) and m["weight_change_over_bound"] <= 1.0
    return "holds" if within else "fails"


def _proposition_1(m: dict) -> str:
    ratios = [x for x in (m["ratio_5_6"], m["ratio_10_11"]) if x is not None]
    if not ratios:
        return "n/a"
    worst = max(ratios)
    return "holds" if worst < MUCH_LESS else "partly" if worst < LESS else "fails"


def _theorem_2(m: dict) -> str:
    if m["trials"] < 2:
        return "n/a"
    if m["mu_rises_above_noise"] > 0:
        return "fails"
    return "holds" if m["mu_falls_above_noise"] > 0 else "fails: mu does not move"


def _conjecture(m: dict) -> str:
    ratios = (m["position_ratio"], m["force_ratio"])
    if m["trials"] < 2 or None in ratios:
        return "n/a"
    return "holds" if all(r < 1 - NOISE for r in ratios) else "fails"


def verdicts(m: dict) -> list[tuple[str, str, str]]:
    """(claim, what was measured, verdict) rows for a report."""

    def fmt(x):
        return "n/a" if x is None else f"{x:.3g}"

    stopped = "" if m["trials"] >= m["trials_asked"] else ", the others stopped or not run"
    theorem_1 = (
        f"{m['trials']}/{m['trials_asked']} trials without a monitor stop{stopped}; "
        f"peak constraint residual {m['peak_residual']:.2g} of at most "
        f"{m['residual_bound']:g}; peak joint error "
        f"{m['peak_position_error_deg']:.3g} deg"
    )
    learned, entry = m.get("learned", LEARNED["network"])
    corollary_3 = (
        f"largest 2-norm of {learned} {m['max_weight_norm']:.3g}, largest change of "
        f"{entry} in a trial {m['largest_weight_change']:.3g}"
        if learned
        else "no compensator: nothing learned"
    )
    if m["weight_change_over_bound"] is not None:
        corollary_3 += f", {m['weight_change_over_bound']:.2g} of Appendix D's bound"
    proposition_1 = (
        f"ratio trials 5/6 {fmt(m['ratio_5_6'])}, 10/11 {fmt(m['ratio_10_11'])}; "
        f"holds below {MUCH_LESS:g}, partly below {LESS:g}"
    )
    theorem_2 = (
        f"{m['mu_rises_above_noise']} rises (> {NOISE:g} relative) in "
        f"{m['trials'] - 1} steps; largest rise {m['largest_mu_rise']:.3g} of the "
        f"previous mu; mu_last / mu_1 = {fmt(m['mu_ratio'])}"
    )
    conjecture = f"last / first: position {fmt(m['position_ratio'])}, force {fmt(m['force_ratio'])}"
    rows = [
        ("Theorem 1: all signals bounded", theorem_1, _theorem_1(m)),
        ("Corollary 3: weights bounded within a trial", corollary_3, _corollary_3(m)),
        ("Proposition 1: successive weight changes nearly equal", proposition_1, _proposition_1(m)),
        ("Theorem 2: mu_p strictly decreasing", theorem_2, _theorem_2(m)),
        ("Conjecture: position and force errors fall", conjecture, _conjecture(m)),
    ]
    if m.get("at_limit") is not None:
        reached, longest, trial, joint = m["at_limit"]
        measured = (
            f"no joint's torque at its effort limit in {m['trials']} trials"
            if not reached
            else f"{reached} of {m['trials']} trials reach a limit; longest {longest:.3g} s "
            f"(joint {joint}, trial {trial})"
        )
        rows.append(
            (
                "Effort limits: the torques stay within the motors' limits",
                measured,
                "holds" if not reached else "fails",
            )
        )
    if m.get("held_out"):
        if m["transfer"] is None:
            measured = f"the {m['held_out']} held-out trials did not all finish"
        else:
            score, count, distance = m["transfer"]
            measured = (
                f"held-out error {score:.3g} of the uncompensated loop's on the same "
                f"{count} tasks (geometric mean of sqrt(position ratio x force ratio), learning "
                f"frozen; median distance from the training tasks {distance:.3g}); holds at "
                f"most {TRANSFER_BOUND:g}"
            )
        rows.append(
            (
                "Transfer: the learned compensation serves held-out tasks",
                measured,
                _transfer_verdict(m),
            )
        )
    return rows


def report(results_dir) -> str:
    m = evaluate(results_dir)
    lines = [
        f"{results_dir}: {m['trials']} trials, {m['wall_time']:.1f} s of trials",
        "mu_p: " + ", ".join(f"{p}: {v:.4f}" for p, v in m["mu"].items()),
    ]
    lines += [f"- {claim}: {verdict} ({measured})" for claim, measured, verdict in verdicts(m)]
    lines += _joint_limits(results_dir)
    return "\n".join(lines)


def _joint_limits(results_dir) -> list[str]:
    """A team of arms from model files: its peak joint speeds and torques against the files'
    limits (mm_drake.report.joint_limits), over the kept logs."""
    from .joint_limits import limits_lines

    results = Results(results_dir)
    team = results.config.team()
    if team.dimension != 3 or not results.logged_trials:
        return []
    return limits_lines(team, {t: results.log(t) for t in results.logged_trials})


def claims_table(results_dirs) -> str:
    """Markdown: one row per claim, one column per results directory (its config's name is
    the directory's name), then mu_p at trials 1, 2, 5, 10, 50, 100, 250."""
    measured = [evaluate(d) for d in results_dirs]
    names = [pathlib.Path(d).name for d in results_dirs]
    lines = ["| claim | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    rows = [verdicts(m) for m in measured]
    for index, (claim, _, _) in enumerate(max(rows, key=len)):
        cells = [f"**{r[index][2]}**: {r[index][1]}" if index < len(r) else "n/a" for r in rows]
        lines.append(f"| {claim} | " + " | ".join(cells) + " |")
    for p in (1, 2, 5, 10, 50, 100, 250):
        if not any(p in m["mu"] for m in measured):
            continue  # no run has that trial
        cells = [f"{m['mu'][p]:.4f}" if p in m["mu"] else "" for m in measured]
        lines.append(f"| mu_{p} | " + " | ".join(cells) + " |")
    lines.append(
        "| wall time of the trials | "
        + " | ".join(f"{m['wall_time']:.1f} s" for m in measured)
        + " |"
    )
    return "\n".join(lines)
