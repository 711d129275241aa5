"""Resuming a partly written results directory: a trials.csv whose last write was cut short
(power loss, a full disk) is repaired on resume (that trial runs again, the same as in an
undisturbed run); other damage is one line, and nothing is changed.
"""
import re
import shutil

import numpy as np
import pytest

from mm_drake import cli
from mm_drake.sweep import Task, run_task
from mm_drake.trials import CSV_COLUMNS

SHORT = ("simulation.trial_duration=0.5",)


def short_task(trials: int) -> Task:
    return Task("t", "t", "", "working", (f"trials={trials}", *SHORT), ())


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Three trials on disk, and four trials straight through."""
    root = tmp_path_factory.mktemp("runs")
    run_task(short_task(3), root / "three")
    straight = run_task(short_task(4), root / "four")
    return root / "three", straight["rows"], root / "four" / "tasks" / "t"


def without_last_column(data: bytes) -> bytes:
    assert CSV_COLUMNS[-1] == "wall_time"
    return re.sub(rb",[^,\r\n]*\r\n", b"\r\n", data)


def without_wall_time(rows):
    return [{k: v for k, v in row.items() if k != "wall_time"} for row in rows]


# how much of trials.csv's end a cut-short write loses: the line break only (the row's text is
# whole), the CR LF, half the last row, the last row and half the one before, all but half the
# header
CUTS = {"lf": 1, "crlf": 2, "half_a_row": "half", "a_row_and_a_half": "row+half",
        "into_the_header": "header"}


@pytest.mark.parametrize("cut", CUTS)
def test_resume_reruns_a_trial_whose_row_was_cut_short(runs, tmp_path, cut):
    three, straight_rows, four = runs
    shutil.copytree(three, tmp_path / "o")
    path = tmp_path / "o" / "tasks" / "t" / "trials.csv"
    data = path.read_bytes()
    lines = data.splitlines(keepends=True)
    lose = {"half": len(lines[-1]) // 2, "row+half": len(lines[-1]) + len(lines[-2]) // 2,
            "header": len(data) - len(lines[0]) // 2}.get(CUTS[cut], CUTS[cut])
    path.write_bytes(data[:-lose])
    result = run_task(short_task(4), tmp_path / "o")
    assert without_wall_time(result["rows"]) == without_wall_time(straight_rows)
    np.testing.assert_array_equal(np.load(path.parent / "weights" / "trial_0004.npy"),
                                  np.load(four / "weights" / "trial_0004.npy"))
    # the file as the writer writes it, byte for byte but for the wall times (CR LF endings)
    assert without_last_column(path.read_bytes()) == without_last_column(
        (four / "trials.csv").read_bytes())


def swap_rows_1_and_2(data: bytes) -> bytes:
    lines = data.splitlines(keepends=True)
    return b"".join([lines[0], lines[2], lines[1], *lines[3:]])


DAMAGE = {  # how the file is damaged, and the line the message must name
    "a line of text": (lambda data: data + b"garbage\r\n", 5),
    "a short row": (lambda data: data + b"4,1.0,2.0\r\n", 5),
    "zeros": (lambda data: data + b"\x00" * 40 + b"\r\n", 5),
    "rows out of order": (swap_rows_1_and_2, 2),
    "another header": (lambda data: b"T" + data[1:], 1),
}


@pytest.mark.parametrize("damage", DAMAGE)
def test_resume_into_other_damage_is_one_line(runs, tmp_path, capsys, damage):
    edit, line = DAMAGE[damage]
    three, _, _ = runs
    out = tmp_path / "o"
    shutil.copytree(three / "tasks" / "t", out)
    path = out / "trials.csv"
    path.write_bytes(edit(path.read_bytes()))
    before = path.read_bytes()
    code = cli.main(["run", "--config", "working", "--set", SHORT[0], "--trials", "5", "--out",
                     str(out), "--resume", "--no-figures", "--quiet"])
    assert code == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"trials.csv line {line} is damaged" in err, err
    assert path.read_bytes() == before  # nothing repaired that cannot be proven
