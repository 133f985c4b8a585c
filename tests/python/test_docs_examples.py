"""Every Python block of README.md and docs/*.md runs alone and prints exactly what it says.

The contract of a block: pasted into a fresh interpreter started in the repository's root, it runs
without error. What it prints is written in the block after a line "# Output:", as comment lines
("# " and then the printed line), and must match exactly; a block without that line must print
nothing. Each block runs in its own interpreter, in its own scratch directory that links every
top-level entry of the repository (so tests/data/... paths work and the files a block writes do not
land in the tree). The interpreters run a few at a time, so the whole set takes seconds.

The shell commands of docs/cli.md (```sh blocks) run the same way, each command in its own shell,
and must exit with status 0.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from _helpers import REPO

PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
OUTPUT_MARK = "# Output:"
PYTHON_BLOCK = re.compile(r"^```python\n(.*?)^```", flags=re.S | re.M)
SHELL_BLOCK = re.compile(r"^```sh\n(.*?)^```", flags=re.S | re.M)
#: The pages whose shell commands run: those that only call the planview command.
SHELL_PAGES = [REPO / "docs" / "cli.md"]
#: Interpreters started at once: a few more than the cores, since most of a block's time is imports.
PARALLEL = max(2, min(8, 2 * (os.cpu_count() or 1)))
TIMEOUT_SECONDS = 300


def blocks() -> list[tuple[str, int, str]]:
    """(page, number on its page from 1, code) of every ```python block."""
    found = []
    for path in PAGES:
        for k, code in enumerate(PYTHON_BLOCK.findall(path.read_text(encoding="utf-8"))):
            found.append((str(path.relative_to(REPO)), k + 1, code))
    return found


def commands() -> list[tuple[str, str]]:
    """(page, command) of every command in the ```sh blocks of SHELL_PAGES, continuation lines joined."""
    found = []
    for path in SHELL_PAGES:
        for block in SHELL_BLOCK.findall(path.read_text(encoding="utf-8")):
            for command in block.replace("\\\n", " ").splitlines():
                if command.strip():
                    found.append((str(path.relative_to(REPO)), command))
    return found


def expected_output(code: str) -> str:
    """The lines after "# Output:" without their "# " prefix; "" when the block has no such line."""
    lines = code.rstrip("\n").splitlines()
    if OUTPUT_MARK not in lines:
        return ""
    tail = lines[lines.index(OUTPUT_MARK) + 1 :]
    assert all(line.startswith("#") for line in tail), "only comment lines may follow '# Output:'"
    return "\n".join(line[2:] if line.startswith("# ") else line[1:] for line in tail)


def run_block(code: str, shell: bool = False) -> subprocess.CompletedProcess[str]:
    """Runs code in a fresh interpreter (or a shell), in a scratch directory that looks like the
    repository root."""
    with tempfile.TemporaryDirectory(prefix="planview-doc-") as scratch:
        for entry in REPO.iterdir():
            if entry.name not in (".git", "build"):
                (Path(scratch) / entry.name).symlink_to(entry)
        env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST")}
        return subprocess.run(
            ["bash", "-c", code] if shell else [sys.executable, "-c", code],
            cwd=scratch,
            capture_output=True,
            text=True,
            timeout=TIMEOUT_SECONDS,
            env=env,
        )


@pytest.fixture(scope="module")
def results() -> dict[tuple[str, object], subprocess.CompletedProcess[str]]:
    """Every block's and command's run, PARALLEL at a time (each still alone in its interpreter),
    by (page, block number) and (page, command)."""
    jobs = [((page, number), code, False) for page, number, code in blocks()]
    jobs += [((page, command), command, True) for page, command in commands()]
    with ThreadPoolExecutor(PARALLEL) as pool:
        runs = list(pool.map(lambda job: run_block(job[1], job[2]), jobs))
    return {key: run for (key, _, _), run in zip(jobs, runs)}


def test_pages_have_examples():
    pages = {page for page, _, _ in blocks()}
    assert "README.md" in pages
    assert len(pages) >= 10
    assert len(blocks()) >= 30


def test_output_convention():
    assert expected_output("print(1)\n# Output:\n# 1\n#\n# 2\n") == "1\n\n2"
    assert expected_output("x = 1  # a comment\n") == ""
    with pytest.raises(AssertionError):
        expected_output("# Output:\n# 1\nprint(1)\n")


@pytest.mark.parametrize(("page", "number", "code"), blocks(), ids=lambda v: str(v).split("\n")[0][:32])
def test_block_runs_alone_and_prints_its_output(results, page, number, code):
    run = results[(page, number)]
    assert run.returncode == 0, f"{page} python block {number} failed:\n{run.stderr}"
    printed = run.stdout.rstrip("\n")
    assert printed == expected_output(code), (
        f"{page} python block {number} printed (its '# Output:' lines must say exactly this):\n{run.stdout}"
    )


def test_cli_page_has_commands():
    assert sum(command.startswith("planview render") for _, command in commands()) >= 5


@pytest.mark.parametrize(("page", "command"), commands(), ids=lambda v: str(v)[:48])
def test_command_runs(results, page, command):
    run = results[(page, command)]
    assert run.returncode == 0, f"{page}: {command!r} exited with {run.returncode}:\n{run.stderr}"
