"""The results directory's file-level guarantees: a trials.csv cut mid-line is cut back to its
last whole line (and other damage is refused, naming the line); a file written through
atomic_save is whole or absent; the CSV columns follow the team's sizes."""

import pytest

from mm_drake.experiment.results import (
    CSV_COLUMNS,
    ResultsError,
    atomic_save,
    csv_columns,
    repair_trials_csv,
)


def _row(trial: int) -> str:
    return ",".join([str(trial)] + ["0.5"] * (len(CSV_COLUMNS) - 1))


def test_the_columns_follow_the_sizes():
    assert csv_columns(2, 3) == CSV_COLUMNS
    assert len(csv_columns(3, 6)) > len(CSV_COLUMNS)
    assert len(set(csv_columns(3, 6))) == len(csv_columns(3, 6))


def test_a_row_cut_short_is_cut_back_to_the_last_whole_line(tmp_path):
    path = tmp_path / "trials.csv"
    whole = ",".join(CSV_COLUMNS) + "\r\n" + _row(1) + "\r\n"
    path.write_bytes((whole + _row(2)[:7]).encode())
    assert repair_trials_csv(path) is True
    assert path.read_bytes() == whole.encode()
    assert repair_trials_csv(path) is False  # whole now: nothing cut


def test_a_row_out_of_order_is_refused_naming_the_line(tmp_path):
    path = tmp_path / "trials.csv"
    path.write_text(",".join(CSV_COLUMNS) + "\n" + _row(1) + "\n" + _row(3) + "\n")
    with pytest.raises(ResultsError, match="3"):
        repair_trials_csv(path)


def test_a_failed_write_leaves_no_file(tmp_path):
    path = tmp_path / "weights" / "trial_0001.npy"

    def full_disk(handle):
        handle.write(b"half")
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError) as error:
        atomic_save(path, full_disk)
    assert error.value.filename == str(path)
    assert list(path.parent.iterdir()) == []
    atomic_save(path, lambda handle: handle.write(b"whole"))
    assert path.read_bytes() == b"whole"
