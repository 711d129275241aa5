"""Graphviz pictures of Drake diagrams: the .dot text always, SVG where `dot` exists."""

from __future__ import annotations

import pathlib
import re
import shutil
import subprocess


def write_graphviz(system, stem, max_depth: int | None = None) -> list[pathlib.Path]:
    """Writes STEM.dot and, when graphviz's `dot` is on PATH, STEM.svg; returns the paths."""
    stem = pathlib.Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    dot_path = stem.with_suffix(".dot")
    dot_path.write_text(graphviz_string(system, max_depth))
    written = [dot_path]
    if shutil.which("dot"):
        svg_path = stem.with_suffix(".svg")
        subprocess.run(["dot", "-Tsvg", str(dot_path), "-o", str(svg_path)], check=True)
        written.append(svg_path)
    return written


def graphviz_string(system, max_depth: int | None = None) -> str:
    """The diagram's graphviz text, with Drake's system ids renumbered in order of appearance
    and the edges sorted, so that the text is the same from run to run."""
    text = system.GetGraphvizString(max_depth=max_depth)
    ids: dict[str, str] = {}

    def stable(match):  # system ids depend on how many systems the process made before
        return match.group(1) + ids.setdefault(match.group(2), str(len(ids)))

    text = re.sub(r"(\b_|clusters|cluster|\bs)(\d+)", stable, text)
    return _sort_edge_runs(text)


def _sort_edge_runs(text: str) -> str:
    """Drake lists the edges in hash order: sort each run of edge lines."""
    lines, out, run = text.splitlines(keepends=True), [], []
    for line in lines:
        if " -> " in line:
            run.append(line)
            continue
        out.extend(sorted(run))
        run = []
        out.append(line)
    out.extend(sorted(run))
    return "".join(out)
