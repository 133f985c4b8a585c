"""The README's Python examples run, in order, as written (one namespace, like a reader's session)."""

from __future__ import annotations

import os
import re

import pytest
from _helpers import REPO


def python_blocks() -> list[str]:
    text = (REPO / "README.md").read_text()
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


def test_readme_has_examples():
    assert len(python_blocks()) >= 10


def test_readme_examples_run_in_order(tmp_path, monkeypatch):
    pytest.importorskip("torch")
    # Examples write files: run in a scratch directory where tests/ (the data they read) is a link.
    (tmp_path / "tests").symlink_to(REPO / "tests")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv(
        "PYTHONPATH", os.pathsep.join([str(REPO / "tests" / "python"), os.environ.get("PYTHONPATH", "")])
    )
    namespace: dict = {"__name__": "__readme__"}
    for i, block in enumerate(python_blocks()):
        try:
            exec(compile(block, f"README.md python block {i + 1}", "exec"), namespace)
        except Exception as e:  # noqa: BLE001 - report which block failed
            raise AssertionError(f"README python block {i + 1} failed: {e!r}\n{block}") from e
