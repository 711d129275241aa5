"""The README and its pages (docs/*.md) as a newcomer uses them: every `mm-drake` command in
them parses and, where it names a config or a sweep, loads and validates (`--check`: nothing
simulated); every script they name exists; the README's Python quick start runs. And the
reference (docs/REFERENCE.md, generated: its commands are placeholders) is current."""

import contextlib
import io
import pathlib
import re
import shlex

import pytest

from mm_drake import cli
from mm_drake.config import load_config
from mm_drake.report.docs import REFERENCE_PATH, reference

ROOT = pathlib.Path(__file__).parents[1]
README = (ROOT / "README.md").read_text()
GUIDE = (ROOT / "docs" / "GUIDE.md").read_text()  # the rest of the README's old front page
# The pages beside the reference, found by name, so that a page added later is covered.
PAGES = sorted(p for p in (ROOT / "docs").glob("*.md") if p.name != "REFERENCE.md")
DOCS = {"README.md": README} | {f"docs/{p.name}": p.read_text() for p in PAGES}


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
    "mm-drake run --check",
    "mm-drake config FILE",
    "mm-drake sweep FILE --check",
    "mm-drake run --resume",
    "mm-drake run --trials 3",
    "mm-drake run --trials 1 --no-figures",
    "mm-drake pose",
    "mm-drake bench",
}


def commands(text: str) -> list[str]:
    return [c for c in readme_commands(text) if c not in MENTIONS and not c.startswith("mm-drake:")]


COMMANDS = [(doc, command) for doc, text in DOCS.items() for command in commands(text)]


def test_the_readme_and_its_pages_have_their_commands():
    assert len(COMMANDS) >= 30
    assert "mm-drake run --trials 3 --out results/first" in commands(GUIDE)
    assert "docs/BASELINES.md" in DOCS, "the pages are not found"
    assert any(
        c.startswith("mm-drake sweep scripts/comparison_sweep.yaml")
        for c in commands(DOCS["docs/BASELINES.md"])
    )


def _quiet(argv) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return code, err.getvalue().strip()


@pytest.mark.parametrize(("doc", "command"), COMMANDS, ids=[f"{d}: {c}" for d, c in COMMANDS])
def test_every_readme_command_is_valid(doc, command, monkeypatch):
    monkeypatch.chdir(ROOT)  # the commands' paths are relative to the repository root, any page's
    argv = shlex.split(command)[1:]
    try:
        args = cli.parser().parse_args(argv)
    except SystemExit as stop:  # --help, --version
        assert stop.code == 0 and argv[0].startswith("--"), command
        return
    if args.command == "run" and args.resume:  # it continues a results directory: parsed
        return
    if args.command in ("run", "sweep"):
        code, err = _quiet(argv + ["--check"])
        assert code == 0, f"{doc}: {command}: {err}"
    elif args.command in ("config", "configs", "docs"):
        code, err = _quiet(argv)
        assert code == 0, f"{doc}: {command}: {err}"
    elif args.command in ("diagram", "sensitivity"):
        load_config(args.config)
    # figures, claims, table (and run --resume): they read results directories a clone does not
    # have; parsed


@pytest.mark.parametrize("doc", DOCS)
def test_every_script_the_readme_names_exists(doc):
    """Paths in the text are relative to the repository root, as commands are (links, relative to
    their page, are tests/test_links.py's)."""
    pattern = r"\b((?:scripts|tests|mm_drake|docs)/[\w/.-]+\.(?:py|sh|yaml|md))"
    named = set(re.findall(pattern, re.sub(r"\[[^\]]*\]\([^)]*\)", "", DOCS[doc])))
    assert named or doc != "README.md"
    missing = sorted(path for path in named if not (ROOT / path).exists())
    assert not missing, doc


def test_the_python_quick_start_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    block = GUIDE.split("```python\n", 1)[1].split("```", 1)[0]
    exec(compile(block, "docs/GUIDE.md", "exec"), {})
    printed = capsys.readouterr().out.splitlines()
    assert float(printed[0]) == pytest.approx(3.5911, abs=1e-4)
    first, second = (float(x) for x in printed[1].strip("[]").split(","))
    assert first == pytest.approx(1.48, abs=0.01) and second == pytest.approx(1.47, abs=0.01)
    assert (tmp_path / "results" / "python-integral" / "trials.csv").exists()


def test_the_committed_reference_is_current():
    assert REFERENCE_PATH.read_text() == reference(), (
        "docs/REFERENCE.md is stale: run `mm-drake docs > docs/REFERENCE.md`"
    )


def test_the_reference_names_every_config_field():
    import dataclasses as dc

    from mm_drake.config.schema import Config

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
