"""The README's promises that test_docs_examples.py does not run: its length, the Quickstart's two
commands, its links, and its CMake lines (those of the consumer example that the C++ tests build).
The C++ in docs/ is included from that example's files, never copied by hand."""

from __future__ import annotations

import re

from _helpers import REPO

README = (REPO / "README.md").read_text(encoding="utf-8")
DOCS = sorted((REPO / "docs").glob("*.md"))
CONSUMER = REPO / "examples" / "cpp_consumer"
FENCED = re.compile(r"^```(\w*)\n(.*?)^```", flags=re.S | re.M)
#: Markdown links and images, without those inside code blocks.
LINK = re.compile(r"\]\(([^)\s]+)\)")
#: Documents that are written alongside: their links are checked once they exist.
WRITTEN_ALONGSIDE = {"CHANGELOG.md"}


def fenced(text: str, language: str) -> list[str]:
    return [code for lang, code in FENCED.findall(text) if lang == language]


def prose(text: str) -> str:
    return FENCED.sub("", text)


def test_readme_is_short():
    assert len(README.splitlines()) <= 250


def test_quickstart_has_the_two_commands():
    quickstart = README.split("## Quickstart", 1)[1].split("\n## ", 1)[0]
    commands = fenced(quickstart, "sh")
    assert commands == ["pip install . && planview demo --out plan.png\nbash tests/run.sh\n"]


def test_readme_links_resolve():
    targets = [t for t in LINK.findall(prose(README)) if not re.match(r"^[a-z]+:", t)]
    assert len(targets) >= 15
    for target in targets:
        path = target.split("#", 1)[0]
        if path in WRITTEN_ALONGSIDE and not (REPO / path).exists():
            continue
        assert (REPO / path).exists(), f"README.md links to {target}, which does not exist"


def test_readme_links_every_docs_page():
    for page in DOCS:
        assert f"](docs/{page.name})" in README, f"README.md does not link docs/{page.name}"


def test_readme_cmake_lines_are_the_consumer_examples():
    consumer = (CONSUMER / "CMakeLists.txt").read_text(encoding="utf-8")
    blocks = fenced(README, "cmake")
    assert blocks
    for block in blocks:
        for line in block.splitlines():
            if line.strip() and not line.lstrip().startswith("#"):
                assert line in consumer, f"README.md's CMake line {line!r} is not in the consumer's"


def test_cpp_in_the_docs_is_included_from_tested_files():
    assert not fenced(README, "cpp"), "README.md links examples/cpp_consumer/main.cpp instead"
    included = 0
    for page in DOCS:
        text = page.read_text(encoding="utf-8")
        for language in ("cpp", "cmake"):
            for block in fenced(text, language):
                lines = [line for line in block.splitlines() if line.strip()]
                assert len(lines) == 1 and lines[0].startswith('--8<-- "examples/cpp_consumer/'), (
                    f"docs/{page.name}: a {language} block must be a snippet include of examples/cpp_consumer"
                )
                assert (REPO / lines[0].split('"')[1]).is_file()
                included += 1
    assert included >= 2
