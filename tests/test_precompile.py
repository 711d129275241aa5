"""python -m mm_drake.studies.precompile (run by scripts/setup.sh) warms the cache once per source:
it runs
each team kind when its stamp is missing or stale, and nothing when it is fresh. The warm-up
itself (compiling) is replaced by a recorder here; scripts/benchmark.py --cold times the real
one."""

import json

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
    assert precompile.main([]) == 0
    assert warmed == list(precompile.WARM_CONFIGS)
    assert json.loads(path.read_text())["kernel_digest"] == precompile.KERNEL_DIGEST
    assert precompile.is_fresh()
    assert precompile.main([]) == 0 and warmed == list(precompile.WARM_CONFIGS)  # fresh: none
    assert "fresh" in capsys.readouterr().out
    path.write_text(json.dumps({**precompile.stamp(), "kernel_digest": "0" * 64}))
    assert not precompile.is_fresh()  # another source's kernels
    precompile.main([])
    assert warmed == 2 * list(precompile.WARM_CONFIGS)
    precompile.main(["--force"])
    assert len(warmed) == 3 * len(precompile.WARM_CONFIGS)


def test_the_stamp_lies_in_numbas_cache_of_the_package(monkeypatch, tmp_path):
    monkeypatch.setattr("numba.config.CACHE_DIR", str(tmp_path))
    assert precompile.stamp_path().parent.parent == tmp_path
