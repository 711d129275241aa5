"""The wheel works outside the repository (issue 34): `python -m build` gives a wheel; installed
in a fresh venv, in a folder with no checkout, it runs a short run of `working`, `mm-drake bench
--check`, `mm-drake configs`, `mm-drake docs` and a real-robot config (its URDF and meshes
resolved through example-robot-data, the package that ships them). Marked slow: the venv's
install takes about 2 minutes, the runs about 2 more (the kernels compile there afresh)."""

import os
import pathlib
import subprocess
import sys
import venv

import pytest

REPO = pathlib.Path(__file__).parents[1]


def _run(command, cwd, env, timeout=900):
    done = subprocess.run(
        command, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout
    )
    assert done.returncode == 0, (
        f"{' '.join(map(str, command))}: exit {done.returncode}\n{done.stdout[-2000:]}"
        f"\n{done.stderr[-2000:]}"
    )
    return done.stdout


@pytest.mark.slow
def test_the_wheel_installs_and_runs_outside_the_repository(tmp_path):
    wheels = tmp_path / "dist"
    source = tmp_path / "source"  # a copy of the tracked files: the checkout stays clean
    files = subprocess.run(
        ["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True
    ).stdout.split(b"\0")
    for name in filter(None, files):
        path = REPO / name.decode()
        if path.is_file():
            target = source / name.decode()
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(path.read_bytes())
    _run([sys.executable, "-m", "build", "--wheel", "--outdir", wheels, source], tmp_path, None)
    (wheel,) = wheels.glob("mm_drake-*.whl")
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    python, tool = env_dir / "bin" / "python", env_dir / "bin" / "mm-drake"
    _run([python, "-m", "pip", "install", "--quiet", wheel], tmp_path, None)
    work = tmp_path / "elsewhere"  # no checkout, no mm_drake folder, nothing on the path
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV"))}
    env.update(MPLBACKEND="Agg", NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    where = _run([python, "-c", "import mm_drake; print(mm_drake.__file__)"], work, env)
    assert str(env_dir) in where and str(REPO) not in where
    _run([tool, "run", "--config", "working", "--trials", "2", "--out", "w", "--quiet"], work, env)
    assert (work / "w" / "trials.csv").read_text().count("\n") == 3
    assert (work / "w" / "figures" / "fig11_control_error.png").exists()
    assert "quick-3" in _run([tool, "bench", "--check", "--out", "b"], work, env)
    configs = _run([tool, "configs"], work, env)
    assert all(name in configs for name in ("working", "ur5-pair", "baxter", "task-family"))
    assert _run([tool, "docs"], work, env) == (REPO / "docs" / "REFERENCE.md").read_text()
    args = ["run", "--config", "ur5-pair", "--trials", "1", "--out", "u", "--quiet"]
    _run([tool, *args, "--no-figures"], work, env)
    assert (work / "u" / "trials.csv").read_text().count("\n") == 2
