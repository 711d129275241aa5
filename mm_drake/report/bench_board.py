"""The boards of `mm-drake bench` from its bench.json data: leaderboard.md (the ranking, then
every cell's measures as median [min, max] over the seeds), leaderboard.html (the same, and mu
against trial per team and scenario for every law, the seeds as a band: one file, the plots
inline) and `--compare A.json B.json` (what changed between two runs)."""

from __future__ import annotations

import base64
import html
import io
import math
import pathlib

from ..experiment.bench_suite import MEASURES

HEADINGS = {
    "mu_ratio": "mu_last/mu_1",
    "rises": "rises of mu",
    "position_ratio": "position / uncomp.",
    "force_ratio": "force / uncomp.",
    "peak_torque": "peak torque (N m)",
    "wall_per_trial": "s per trial",
}


def number(x) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    if isinstance(x, int) or float(x).is_integer() and abs(x) < 1e6:
        return f"{x:.0f}"
    return f"{x:.3g}"


def spread_text(values) -> str:
    median, low, high = values
    if median is None:
        return "-"
    if low == high:
        return number(median)
    return f"{number(median)} [{number(low)}, {number(high)}]"


def ranking(data: dict) -> list[tuple]:
    """(rank or None, law, its score entry) in board order: ranked laws by score, then the
    unranked."""
    scores = data["scores"]
    if data.get("only") == "transfer":  # a board of the transfer column alone
        scores = {name: entry["transfer"] for name, entry in scores.items()}
    ranked = sorted((n for n, s in scores.items() if s["ranked"]), key=lambda n: scores[n]["score"])
    others = [n for n in scores if not scores[n]["ranked"]]
    scores = data["scores"]
    return [(i + 1, n, scores[n]) for i, n in enumerate(ranked)] + [
        (None, n, scores[n]) for n in others
    ]


def md(text) -> str:
    """Text from a law (its name, its about line, its errors) as inert Markdown on one line: no
    markup, link, HTML tag or table cell of its own; at most 300 characters."""
    text = " ".join(str(text).split())
    text = text[:297] + "..." if len(text) > 300 else text
    return "".join("\\" + c if c in MARKDOWN_SPECIAL else c for c in text)


MARKDOWN_SPECIAL = set("\\`*_[]<>#|~")  # "(" is markup only after "]", which is escaped


def _status(entry: dict) -> str:
    if entry.get("failed"):
        return f"failed: {entry['failed']}"
    if entry["runs"] == 0:
        return "repetition not run (--only transfer)"
    if entry["ranked"]:
        parts = [
            f"{entry['diverged']} of {entry['runs']} runs diverged" if entry["diverged"] else "",
            f"{entry['left_out']} left out (the uncompensated loop diverged in trial 1)"
            if entry.get("left_out")
            else "",
        ]
        return "; ".join(part for part in parts if part)
    if entry["unfinished"]:
        return f"not ranked: {entry['unfinished']} of {entry['runs']} runs unfinished"
    return f"not ranked: {entry['unmeasured']} of {entry['runs']} runs without a reference"


def _earlier(cell: dict) -> str:
    """A cell's note where its errors were compared before the suite's last trial (the
    uncompensated run diverged there)."""
    if cell.get("left_out"):
        return " (not scored: the uncompensated loop diverged in trial 1)"
    at = cell.get("compared_earlier") or []
    if not at:
        return ""
    return f" (errors at trial {', '.join(map(str, at))}: the uncompensated loop diverged after)"


def markdown(data: dict, command: str = "") -> str:
    teams = ", ".join(f"{t['name']} ({t['trials']} trials)" for t in data["teams"])
    lines = [
        f"# mm-drake bench: suite {data['suite']}",
        "",
        f"mm_drake {data['package_version']}, {data['created']}; teams {teams}; scenarios "
        f"{', '.join(data['scenarios'])}; seeds {', '.join(map(str, data['seeds']))}."
        + (f" Command: `{command}`." if command else ""),
        "",
        f"Score: {data['score_formula']}.",
        *(["", f"Transfer: {data['transfer_formula']}."] if "transfer_cells" in data else []),
        "",
        "| rank | law | score | "
        + ("transfer | " if "transfer_cells" in data else "")
        + "runs | note | what it is |",
        "|---|---|---|" + ("---|" if "transfer_cells" in data else "") + "---|---|---|",
    ]
    about = {law["name"]: law for law in data["laws"]}
    for rank, name, entry in ranking(data):
        lines.append(
            f"| {rank or '-'} | {md(name)} | {number(entry['score'])} | "
            + (f"{_transfer_text(entry)} | " if "transfer_cells" in data else "")
            + f"{entry['runs']} | {md(_status(entry))} | {md(about[name]['about'])} |"
        )
    lines += [
        "",
        "Every cell: median [min, max] over the seeds; position and force errors at the last "
        "trial over the uncompensated loop's (1: learns nothing; where that loop diverged, at "
        "the last trial it finished, as the cell says); `partial` marks a cell with runs "
        "unfinished.",
        "",
        "| team | scenario | law | " + " | ".join(HEADINGS[m] for m in MEASURES) + " | diverged |",
        "|---|---|---|" + "---|" * (len(MEASURES) + 1),
    ]
    order = {name: index for index, (_, name, _) in enumerate(ranking(data))}
    cells = sorted(data["cells"], key=lambda c: (c["team"], c["scenario"], order[c["law"]]))
    for cell in cells:
        mark = "" if cell["complete"] else f" (partial: {cell['partial']} unfinished)"
        mark += _earlier(cell)
        diverged = "; ".join(
            f"seed {d['seed']} trial {d['trial']}: {d['reason']}" for d in cell["divergences"]
        )
        lines.append(
            f"| {cell['team']} | {cell['scenario']} | {md(cell['law'])}{mark} | "
            + " | ".join(spread_text(cell[m]) for m in MEASURES)
            + f" | {md(diverged) if diverged else '-'} |"
        )
    lines += transfer_lines(data, order)
    lines += [
        "",
        "Config digests (sha256 of each run's resolved config) and every run's trials: bench.json.",
    ]
    return "\n".join(lines) + "\n"


def _transfer_text(entry: dict) -> str:
    """A law's transfer score, with its divergences; '-' before quick-2 / standard-3."""
    transfer = entry.get("transfer")
    if not transfer:
        return "-"
    if not transfer["ranked"]:
        return f"- ({transfer['unfinished'] + transfer['unmeasured']} runs unmeasured)"
    note = (
        f" ({transfer['diverged']} of {transfer['runs']} diverged)" if transfer["diverged"] else ""
    )
    return number(transfer["score"]) + note


TRANSFER_HEADINGS = ("team", "law", "team score", "transfer ratio", "held-out distance", "diverged")


def transfer_caption(data: dict) -> str:
    return (
        "Transfer (per team: "
        + ", ".join(
            f"{t['team']} {t['trials']} trials, the last {t['held_out']} held out"
            for t in data["transfer"]
        )
        + "; ideal plant): the held-out error over the uncompensated loop's on the same tasks; "
        "team score: the geometric mean over the seeds (a diverged run 10), transfer ratio: "
        "median [min, max] of the finished runs."
    )


def transfer_rows(data: dict, order: dict) -> list[tuple]:
    """The transfer cells as rows of TRANSFER_HEADINGS: per team and law, the team score, the
    runs' transfer ratio (median [min, max] over the seeds), the held-out tasks' median
    distance from training, the divergences."""
    rows = []
    for cell in sorted(data["transfer_cells"], key=lambda c: (c["team"], order[c["law"]])):
        distances = [r.get("distance") for r in cell["runs"] if r.get("distance") is not None]
        distance = number(sorted(distances)[len(distances) // 2]) if distances else "-"
        diverged = "; ".join(
            f"seed {d['seed']} trial {d['trial']}: {d['reason']}" for d in cell["divergences"]
        )
        rows.append(
            (
                cell["team"],
                cell["law"],
                number(team_transfer_score(cell)),
                spread_text(cell["transfer_ratio"]),
                distance,
                diverged or "-",
            )
        )
    return rows


def transfer_lines(data: dict, order: dict) -> list[str]:
    """The transfer section of leaderboard.md (none before quick-2 / standard-3)."""
    if "transfer_cells" not in data:
        return []
    lines = ["", transfer_caption(data), ""]
    lines += ["| " + " | ".join(TRANSFER_HEADINGS) + " |", "|---" * len(TRANSFER_HEADINGS) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in transfer_rows(data, order)]
    return lines


def team_transfer_score(cell: dict):
    """The geometric mean of a transfer cell's runs' ratios over the seeds (a diverged run
    counts as it does in the law's transfer score); None where a run is unmeasured."""
    ratios = [r.get("transfer_ratio") for r in cell["runs"]]
    if not ratios or any(v is None or not v > 0 for v in ratios):
        return None
    return math.exp(sum(math.log(v) for v in ratios) / len(ratios))


def mu_figure(data: dict, team: str, scenario: str) -> str:
    """mu against trial for every law on one team and scenario: the median over the seeds as a
    line, min to max as a band; a PNG as base64 text."""
    cells = [c for c in data["cells"] if c["team"] == team and c["scenario"] == scenario]
    return _series_figure(cells, "mu", "mu (rad s^-1.5)", f"{team}, {scenario}")


def transfer_figure(data: dict, team: str) -> str:
    """The train and held-out curves of every law on one transfer team: sqrt(position error x
    force error) against trial (median over the seeds, band min-max), the held-out trials
    shaded; a PNG as base64 text."""
    cells = [c for c in data.get("transfer_cells", []) if c["team"] == team]
    entry = next(t for t in data["transfer"] if t["team"] == team)
    held = (entry["trials"] - entry["held_out"] + 0.5, entry["trials"] + 0.5)
    return _series_figure(
        cells, "error", "sqrt(position x force error)", f"{team}, transfer", shade=held
    )


def _series_figure(cells, key: str, ylabel: str, title: str, shade=None) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    figure, axes = plt.subplots(figsize=(6.4, 3.6))
    if shade is not None:
        axes.axvspan(*shade, color="0.9", label="held out, frozen")
    for cell in cells:
        series = [r.get(key) or [] for r in cell["runs"]]
        length = max((len(s) for s in series), default=0)
        if not length:
            continue
        grid = np.full((len(series), length), np.nan)
        for row, values in enumerate(series):
            grid[row, : len(values)] = [np.nan if v is None else v for v in values]
        trials = np.arange(1, length + 1)
        with np.errstate(all="ignore"):
            import warnings

            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                median = np.nanmedian(grid, axis=0)
                low, high = np.nanmin(grid, axis=0), np.nanmax(grid, axis=0)
        (line,) = axes.plot(trials, median, label=cell["law"], linewidth=1.4)
        axes.fill_between(trials, low, high, color=line.get_color(), alpha=0.2, linewidth=0)
    axes.set_yscale("log")
    axes.set_xlabel("trial")
    axes.set_ylabel(ylabel)
    axes.set_title(f"{title}: median over seeds, band min-max")
    axes.legend(fontsize=7, ncol=2)
    figure.tight_layout()
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=90)
    plt.close(figure)
    return base64.b64encode(buffer.getvalue()).decode()


def html_page(data: dict, command: str = "") -> str:
    """leaderboard.html: one self-contained page (no link, no script: the plots inline)."""
    esc = html.escape
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'>",
        f"<title>mm-drake bench {esc(data['suite'])}</title>",
        "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;"
        "font-size:13px}td,th{border:1px solid #bbb;padding:3px 6px}th{background:#eee}"
        ".partial{background:#fee}</style></head><body>",
        f"<h1>mm-drake bench: suite {esc(data['suite'])}</h1>",
        f"<p>mm_drake {esc(data['package_version'])}, {esc(data['created'])}. "
        + (f"Command: <code>{esc(command)}</code>. " if command else "")
        + f"Score: {esc(data['score_formula'])}.</p>",
        *(
            [f"<p>Transfer: {esc(data['transfer_formula'])}.</p>"]
            if "transfer_cells" in data
            else []
        ),
        "<table><tr><th>rank</th><th>law</th><th>score</th>"
        + ("<th>transfer</th>" if "transfer_cells" in data else "")
        + "<th>runs</th><th>note</th><th>what it is</th></tr>",
    ]
    about = {law["name"]: law for law in data["laws"]}
    for rank, name, entry in ranking(data):
        parts.append(
            f"<tr><td>{rank or '-'}</td><td>{esc(name)}</td><td>{number(entry['score'])}</td>"
            + (f"<td>{esc(_transfer_text(entry))}</td>" if "transfer_cells" in data else "")
            + f"<td>{entry['runs']}</td><td>{esc(_status(entry))}</td>"
            f"<td>{esc(about[name]['about'])}</td></tr>"
        )
    parts.append("</table>")
    if "transfer_cells" in data:
        order = {name: index for index, (_, name, _) in enumerate(ranking(data))}
        parts.append(f"<h2>Transfer</h2><p>{esc(transfer_caption(data))}</p><table>")
        parts.append("<tr>" + "".join(f"<th>{esc(h)}</th>" for h in TRANSFER_HEADINGS) + "</tr>")
        for row in transfer_rows(data, order):
            parts.append("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in row) + "</tr>")
        parts.append("</table>")
        for entry in data["transfer"]:
            image = transfer_figure(data, entry["team"])
            parts.append(
                f"<img alt='train and held-out errors' src='data:image/png;base64,{image}'>"
            )
    for team in data["teams"]:
        for scenario in data["scenarios"]:
            parts.append(f"<h2>{esc(team['name'])}, {esc(scenario)}</h2>")
            image = mu_figure(data, team["name"], scenario)
            parts.append(f"<img alt='mu against trial' src='data:image/png;base64,{image}'>")
            parts.append(
                "<table><tr><th>law</th>"
                + "".join(f"<th>{esc(HEADINGS[m])}</th>" for m in MEASURES)
                + "<th>diverged</th></tr>"
            )
            for cell in data["cells"]:
                if cell["team"] != team["name"] or cell["scenario"] != scenario:
                    continue
                diverged = "; ".join(
                    f"seed {d['seed']} trial {d['trial']}: {d['reason']}"
                    for d in cell["divergences"]
                )
                partial = "" if cell["complete"] else f" (partial: {cell['partial']} unfinished)"
                partial += _earlier(cell)
                parts.append(
                    f"<tr{'' if cell['complete'] else ' class=partial'}>"
                    f"<td>{esc(cell['law'] + partial)}</td>"
                    + "".join(f"<td>{esc(spread_text(cell[m]))}</td>" for m in MEASURES)
                    + f"<td>{esc(diverged or '-')}</td></tr>"
                )
            parts.append("</table>")
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def write_boards(data: dict, out, command: str = "") -> list[pathlib.Path]:
    out = pathlib.Path(out)
    paths = [out / "leaderboard.md", out / "leaderboard.html"]
    paths[0].write_text(markdown(data, command))
    paths[1].write_text(html_page(data, command))
    return paths


def compare(a: dict, b: dict, a_name: str = "A", b_name: str = "B") -> str:
    """What changed from bench A to bench B: the suite, the scores, and every cell's medians
    that differ (markdown)."""
    lines = [f"# mm-drake bench --compare {a_name} {b_name}", ""]
    if a["suite"] != b["suite"]:
        lines += [
            f"The suites differ: {a['suite']} and {b['suite']}: not comparable cell by cell.",
            "",
        ]
    for key in ("package_version", "suite_digest"):
        if a.get(key) != b.get(key):
            lines.append(f"- {key}: {a.get(key)} -> {b.get(key)}")
    digests_a = {law["name"]: law["digest"] for law in a["laws"]}
    digests_b = {law["name"]: law["digest"] for law in b["laws"]}
    for name in sorted(set(digests_a) | set(digests_b)):
        if digests_a.get(name) != digests_b.get(name):
            state = (
                "only in B"
                if name not in digests_a
                else "only in A"
                if name not in digests_b
                else "changed (its settings, files or factory source)"
            )
            lines.append(f"- law {name}: {state}")
    lines += [
        "",
        "| law | score A | score B | change | transfer A | transfer B |",
        "|---|---|---|---|---|---|",
    ]
    for name in sorted(set(a["scores"]) | set(b["scores"])):
        sa, sb = a["scores"].get(name, {}).get("score"), b["scores"].get(name, {}).get("score")
        change = f"{(sb / sa - 1) * 100:+.1f} %" if sa and sb else "-"
        ta, tb = (_transfer_text(x["scores"].get(name, {})) for x in (a, b))
        lines.append(f"| {name} | {number(sa)} | {number(sb)} | {change} | {ta} | {tb} |")
    cells_b = {(c["law"], c["team"], c["scenario"]): c for c in b["cells"]}
    changed = []
    for cell in a["cells"]:
        other = cells_b.get((cell["law"], cell["team"], cell["scenario"]))
        if other is None:
            continue
        for measure in MEASURES:
            if measure == "wall_per_trial":
                continue
            x, y = cell[measure][0], other[measure][0]
            if x != y and not (x is not None and y is not None and abs(x - y) <= 1e-12 * abs(x)):
                changed.append(
                    f"| {cell['law']} | {cell['team']} | {cell['scenario']} | {HEADINGS[measure]} "
                    f"| {number(x)} | {number(y)} |"
                )
    lines += [""]
    if changed:
        lines += [
            "Cells whose median changed (wall times left out):",
            "",
            "| law | team | scenario | measure | A | B |",
            "|---|---|---|---|---|---|",
            *changed,
        ]
    else:
        lines.append("No cell's median changed (wall times left out).")
    return "\n".join(lines) + "\n"
