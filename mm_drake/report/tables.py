"""The README's tables as markdown, from results directories: the paper's claims across runs
(`claims.claims_table`), the comparison of controllers and scenarios, and the ambition search,
both from a sweep's summary.csv. `mm-drake table claims|comparison|ambition DIR...` prints them."""

from __future__ import annotations

from ..experiment.seeds import (
    AMBITION_THRESHOLD,
    METRICS,
    group_by_setting,
    read_summary,
    run_outcome,
    stats,
)
from .claims import claims_table
from .delay_study import delay_table


def _spread(values, digits: str = ".3g") -> str:
    """A value, or the median [min, max] of several."""
    if len(set(values)) == 1:
        return format(values[0], digits)
    median, low, high = stats(values)
    return f"{format(median, digits)} [{format(low, digits)}, {format(high, digits)}]"


def comparison_table(out_dirs) -> str:
    """Markdown: for each scenario and controller, the first and last trial's mu, position and
    force errors (one run: with the trial at which each first halves; several seeds: the median
    of the first -> the median [min, max] of the last), the finished runs, mu_last / mu_1, from
    each OUT/summary.csv."""
    rows = [row for out_dir in out_dirs for row in read_summary(out_dir)]

    def cell(group, metric):
        first = [float(r[f"{metric}_first"]) for r in group]
        last = [float(r[f"{metric}_last"]) for r in group]
        if len(group) == 1:
            half = group[0][f"{metric}_half_at"] or "never"
            return f"{first[0]:.3g} -> {last[0]:.3g} ({half})"
        return f"{stats(first)[0]:.3g} -> {_spread(last)}"

    def status(group):
        if len(group) == 1:
            return group[0]["status"]
        finished = sum(r["status"] == "done" for r in group)
        stops = sorted(int(r["trials"]) + 1 for r in group if r["status"] != "done")
        text = f"{finished} of {len(group)} done"
        return text + (f"; stopped at trial {', '.join(map(str, stops))}" if stops else "")

    lines = [
        (
            "| scenario | controller | seeds | trials | mu: first -> last | position error | "
            "force error | mu_last / mu_1 | status |"
        ),
        "|---|---|---|---|---|---|---|---|---|",
    ]
    groups = group_by_setting(rows)
    for (scenario, variant, swept), group in sorted(groups, key=lambda g: g[0][0]):
        name = variant + "".join(f", {k.split('.')[-1]}={v}" for k, v in swept)
        ratios = [run_outcome(r)["ratios"]["mu"] for r in group]
        trials = [float(r["trials"]) for r in group]
        lines.append(
            f"| {scenario} | {name} | {len(group)} | {_spread(trials, '.0f')} | "
            f"{cell(group, 'mu')} | {cell(group, 'position_error')} | "
            f"{cell(group, 'force_error')} | {_spread(ratios)} | {status(group)} |"
        )
    return "\n".join(lines)


def ambition_table(out_dirs) -> str:
    """Markdown: per setting (variant, learning rate and the other swept keys; grouped over the
    seeds), the rises of mu and mu, position and force errors at the last trial as fractions
    of trial 1's (one seed: the values; several: median [min, max]), for how many seeds the three
    are each <= AMBITION_THRESHOLD, and for how many that holds with no rise (the ambition): a
    setting meets it only for most seeds."""
    rows = [row for out_dir in out_dirs for row in read_summary(out_dir)]
    lines = [
        (
            "| variant | learning rate | seeds | rises of mu | mu_last / mu_1 | position | "
            f"force | all three <= {AMBITION_THRESHOLD} | meets (and no rise) |"
        ),
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for (scenario, variant, swept), group in group_by_setting(rows):
        outcomes = [run_outcome(r) for r in group]
        others = [(k, v) for k, v in swept if k != "network.learning_rate"]
        name = (
            variant
            + (f"@{scenario}" if scenario else "")
            + "".join(f", {k.split('.')[-1]}={v}" for k, v in others)
        )
        rate = dict(swept).get("network.learning_rate", "")
        met = sum(o["meets"] for o in outcomes)
        errors = sum(o["errors"] for o in outcomes)
        if len(group) == 1:
            errors_text = "yes" if errors else "no"
            verdict = "yes" if met else "no"
            if group[0]["status"] != "done":
                verdict += f" (status: {group[0]['status']})"
        else:
            errors_text = f"{errors} of {len(group)}"
            verdict = f"{'yes' if met > len(group) / 2 else 'no'}: {met} of {len(group)}"
            stopped = len(group) - sum(o["finished"] for o in outcomes)
            if stopped:
                verdict += f" ({stopped} stopped early)"
        lines.append(
            f"| {name} | {rate} | {len(group)} | "
            f"{_spread([float(o['rises']) for o in outcomes], '.0f')} | "
            + " | ".join(_spread([o["ratios"][m] for o in outcomes], ".3f") for m in METRICS)
            + f" | {errors_text} | {verdict} |"
        )
    return "\n".join(lines)


TABLES = {
    "claims": claims_table,
    "comparison": comparison_table,
    "ambition": ambition_table,
    "delay": delay_table,
}
