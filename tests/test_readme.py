"""The README as a newcomer uses it: every `mm-drake` command in it parses and, where it names
a config or a sweep, loads and validates (`--check`: nothing simulated); every script it names
exists; its Python quick start runs. And the reference (mm_drake/REFERENCE.md) is current."""

import contextlib
import io
import pathlib
import re
import shlex

import pytest

from mm_drake import cli
from mm_drake.config import load_config
from mm_drake.docs import REFERENCE_PATH, reference

ROOT = pathlib.Path(__file__).parents[1]
README = (ROOT / "README.md").read_text()


def readme_commands(text: str) -> list[str]:
    """Every `mm-drake ...` command: lines of code blocks, and inline code spans (which may
    run over a line break) outside them."""
    commands, prose = [], []
    for index, part in enumerate(re.split(r"^```[a-z]*\n", text, flags=re.M)):
        if index % 2:  # inside a fenced block
            commands += [
                line.split("  #")[0].strip()
                for line in part.splitlines()
                if line.startswith("mm-drake")
            ]
        else:
            prose.append(part)
    for span in re.findall(r"`(mm-drake[^`]*)`", "\n".join(prose)):
        commands.append(" ".join(span.split()))
    return commands


# Names of commands in prose, not commands (the ones that need arguments, and the tool itself);
# `mm-drake: ...` is what the tool prints.
MENTIONS = {
    "mm-drake",
    "mm-drake run",
    "mm-drake sweep",
    "mm-drake figures",
    "mm-drake claims",
    "mm-drake table",
    "mm-drake config",
}
COMMANDS = [
    c for c in readme_commands(README) if c not in MENTIONS and not c.startswith("mm-drake:")
]


def test_the_readme_has_its_commands():
    assert len(COMMANDS) >= 30
    assert "mm-drake run --trials 3 --out results/first" in COMMANDS
    assert any(c.startswith("mm-drake sweep scripts/comparison_sweep.yaml") for c in COMMANDS)


def _quiet(argv) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return code, err.getvalue().strip()


@pytest.mark.parametrize("command", COMMANDS)
def test_every_readme_command_is_valid(command, monkeypatch):
    monkeypatch.chdir(ROOT)  # the README's paths are relative to the repository root
    argv = shlex.split(command)[1:]
    try:
        args = cli.parser().parse_args(argv)
    except SystemExit as stop:  # --help, --version
        assert stop.code == 0 and argv[0].startswith("--"), command
        return
    if args.command in ("run", "sweep"):
        code, err = _quiet(argv + ["--check"])
        assert code == 0, f"{command}: {err}"
    elif args.command in ("config", "configs", "docs"):
        code, err = _quiet(argv)
        assert code == 0, f"{command}: {err}"
    elif args.command in ("diagram", "sensitivity"):
        load_config(args.config)
    # figures, claims, table: they read results directories a clone does not have; parsed


def test_every_script_the_readme_names_exists():
    named = set(re.findall(r"\b((?:scripts|tests|mm_drake)/[\w/.-]+\.(?:py|sh|yaml|md))", README))
    assert named
    missing = sorted(path for path in named if not (ROOT / path).exists())
    assert not missing


def test_the_python_quick_start_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    block = README.split("```python\n", 1)[1].split("```", 1)[0]
    exec(compile(block, "README.md", "exec"), {})
    printed = capsys.readouterr().out.splitlines()
    assert float(printed[0]) == pytest.approx(3.5911, abs=1e-4)
    first, second = (float(x) for x in printed[1].strip("[]").split(","))
    assert first == pytest.approx(1.48, abs=0.01) and second == pytest.approx(1.47, abs=0.01)
    assert (tmp_path / "results" / "python-integral" / "trials.csv").exists()


def test_the_committed_reference_is_current():
    assert REFERENCE_PATH.read_text() == reference(), (
        "mm_drake/REFERENCE.md is stale: run `mm-drake docs > mm_drake/REFERENCE.md`"
    )


def test_the_reference_names_every_config_field():
    import dataclasses as dc

    from mm_drake.config import Config

    text = reference()

    def keys(node, prefix=""):
        for field in dc.fields(node):
            value = getattr(node, field.name)
            if dc.is_dataclass(value):
                yield from keys(value, f"{prefix}{field.name}.")
            else:
                yield f"{prefix}{field.name}"

    for key in keys(Config()):
        assert f"| {key} |" in text, key


def test_the_main_job_s_commands_are_valid_and_animate_working(monkeypatch, tmp_path):
    """scripts/main.sh: its mm-drake commands pass the check; `working` and `spatial-pair` draw
    the GIFs and Meshcat recordings the README shows (--animation), the others do not."""
    monkeypatch.chdir(ROOT)
    lines = [
        line
        for line in (ROOT / "scripts" / "main.sh").read_text().splitlines()
        if line.startswith(".venv/bin/mm-drake ")
    ]
    assert lines
    for line in lines:
        argv = shlex.split(line.replace('"$OUT', f'"{tmp_path}'))[1:]
        if argv[0] == "run":
            code, err = _quiet(argv + ["--check"])
            assert code == 0, f"{line}: {err}"
            shown = "working" in argv or "spatial-pair" in argv
            assert ("--animation" in argv) == shown, line
        else:
            cli.parser().parse_args(argv)
