"""python -m mm_drake.studies.precompile (run by scripts/setup.sh) warms the cache once per source:
it runs
each team kind when its stamp is missing or stale, and nothing when it is fresh. The warm-up
itself (compiling) is replaced by a recorder here; scripts/benchmark.py --cold times the real
one."""

import concurrent.futures
import json
import sys

import pytest

from mm_drake.studies import precompile


@pytest.fixture
def stamped(tmp_path, monkeypatch):
    path = tmp_path / precompile.STAMP_NAME
    monkeypatch.setattr(precompile, "stamp_path", lambda: path)
    warmed = []
    monkeypatch.setattr(precompile, "warm", lambda name, out: warmed.append(name))
    return path, warmed


def test_a_missing_or_stale_stamp_runs_every_team_kind_once(stamped, capsys):
    path, warmed = stamped
    assert not precompile.is_fresh()
    assert precompile.main(["--workers", "1"]) == 0
    assert warmed == list(precompile.WARM_CONFIGS)
    assert json.loads(path.read_text())["kernel_digest"] == precompile.KERNEL_DIGEST
    assert precompile.is_fresh()
    assert precompile.main([]) == 0 and warmed == list(precompile.WARM_CONFIGS)  # fresh: none
    assert "fresh" in capsys.readouterr().out
    path.write_text(json.dumps({**precompile.stamp(), "kernel_digest": "0" * 64}))
    assert not precompile.is_fresh()  # another source's kernels
    precompile.main(["--workers", "1"])
    assert warmed == 2 * list(precompile.WARM_CONFIGS)
    precompile.main(["--force", "--workers", "1"])
    assert len(warmed) == 3 * len(precompile.WARM_CONFIGS)


def test_each_python_version_keeps_its_own_stamp():
    """The 3.11 and 3.12 lanes share the cache folder; neither set-up makes the other's stale."""
    assert precompile.stamp_name((3, 11)) != precompile.stamp_name((3, 12))
    assert precompile.STAMP_NAME == precompile.stamp_name(sys.version_info)
    assert precompile.stamp_path().name == precompile.STAMP_NAME


def test_the_stamp_lies_in_numbas_cache_of_the_package(monkeypatch, tmp_path):
    monkeypatch.setattr("numba.config.CACHE_DIR", str(tmp_path))
    assert precompile.stamp_path().parent.parent == tmp_path


def test_the_workers_warm_every_kind_once_and_a_failure_writes_no_stamp(
    stamped, monkeypatch, tmp_path, capsys
):
    """warm_all on an executor (threads here, so that the recorder sees the calls; main uses
    fresh processes): each kind once, each reported; one failed kind raises, and main writes no
    stamp."""
    path, warmed = stamped
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        precompile.warm_all(tmp_path, 2, executor=pool)
    assert sorted(warmed) == sorted(precompile.WARM_CONFIGS)
    out = capsys.readouterr().out
    assert all(f"precompile: {name}: " in out for name in precompile.WARM_CONFIGS), out

    def broken(name, out):
        if name == "three-arms":
            raise RuntimeError("no compiler")
        warmed.append(name)

    monkeypatch.setattr(precompile, "warm", broken)
    warmed.clear()
    with pytest.raises(RuntimeError, match="no compiler"):
        with concurrent.futures.ThreadPoolExecutor(2) as pool:
            precompile.warm_all(tmp_path, 2, executor=pool)
    assert sorted(warmed) == ["spatial-pair", "working"]  # the others ended first
    monkeypatch.setattr(
        precompile, "warm_all", lambda folder, workers: precompile._warm_timed("three-arms", folder)
    )
    with pytest.raises(RuntimeError, match="no compiler"):
        precompile.main(["--workers", "2"])
    assert not path.exists()


def test_the_workers_are_one_per_core_at_most_one_per_kind(monkeypatch):
    assert sorted(precompile.LONGEST_FIRST) == sorted(precompile.WARM_CONFIGS)
    monkeypatch.setattr(precompile.os, "sched_getaffinity", lambda pid: set(range(16)))
    assert precompile.default_workers() == len(precompile.WARM_CONFIGS)
    monkeypatch.setattr(precompile.os, "sched_getaffinity", lambda pid: {0})
    assert precompile.default_workers() == 1
    with pytest.raises(SystemExit):
        precompile.main(["--workers", "0"])


@pytest.mark.slow
def test_fresh_processes_warm_the_real_kinds(tmp_path, capsys):
    """The default path: each kind in a spawned interpreter (what scripts/setup.sh runs; with
    the set-up's cache in place it loads the kernels rather than compiling them)."""
    cpu = precompile.warm_all(tmp_path, 2)
    out = capsys.readouterr().out
    assert all(f"precompile: {name}: " in out for name in precompile.WARM_CONFIGS), out
    assert cpu > 0
    assert all((tmp_path / name / "claims.md").is_file() for name in precompile.WARM_CONFIGS)
