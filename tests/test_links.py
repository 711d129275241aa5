"""Every relative link and image of the README and its pages (docs/*.md, the reference
included) points at a file of the repository, resolved from the page's own folder, and every
`#anchor` at a heading of the page it names (GitHub's anchors: lower case, punctuation dropped,
spaces as hyphens)."""

import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

# Pages written on parallel branches that the README links to before they are merged. Once such a
# page exists, test_pending_pages_are_still_missing fails: take it off this list.
PENDING: set[str] = set()


def prose(text: str) -> str:
    """The text without fenced blocks and code spans, where brackets are not links."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.M | re.S)
    return re.sub(r"`[^`]*`", "", text)


def links(text: str) -> list[str]:
    """The targets of `[text](target)` and `![alt](target)`."""
    return re.findall(r"\]\(([^)\s]+)\)", prose(text))


def anchor(heading: str) -> str:
    text = heading.strip().lower().replace("`", "")
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def anchors(path: pathlib.Path) -> set[str]:
    text = re.sub(r"^```.*?^```", "", path.read_text(), flags=re.M | re.S)
    return {anchor(h) for h in re.findall(r"^#+ (.*)$", text, flags=re.M)}


def test_the_anchor_is_github_s():
    assert anchor("What we changed and why (`working` against `paper`)") == (
        "what-we-changed-and-why-working-against-paper"
    )
    assert anchor("The paper's claims, measured") == "the-papers-claims-measured"


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(doc):
    broken = []
    for target in links(doc.read_text()):
        if re.match(r"[a-z]+:", target):  # https:, mailto:
            continue
        file, _, fragment = target.partition("#")
        path = (doc.parent / file).resolve() if file else doc
        name = path.relative_to(ROOT).as_posix() if path.is_relative_to(ROOT) else str(path)
        if name in PENDING:
            continue
        if not path.is_relative_to(ROOT) or not path.exists():
            broken.append(f"{target}: no file {name}")
        elif fragment and path.suffix == ".md" and fragment not in anchors(path):
            broken.append(f"{target}: no heading #{fragment} in {name}")
    assert not broken, f"{doc.relative_to(ROOT)}: {broken}"


def test_the_readme_links_its_pages():
    linked = set(links((ROOT / "README.md").read_text()))
    pages = {f"docs/{p.name}" for p in DOCS[1:]}
    assert not pages - linked, f"pages the README does not link: {sorted(pages - linked)}"


def test_pending_pages_are_still_missing():
    merged = sorted(name for name in PENDING if (ROOT / name).exists())
    assert not merged, f"merged: take {merged} off PENDING in tests/test_links.py"
