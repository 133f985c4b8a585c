"""Tells whether the planview that this Python imports was built from this tree, so that
tests/run.sh tests the installed package as it is instead of building it again.

It was, when both hold:
- the digest of its compiled sources (headers, bindings, build files), which the build writes
  to planview/source-stamp.txt beside the extension (cmake/planview_source_stamp.cmake), is the
  digest of this tree's;
- every file of this tree's python/planview/ is, byte for byte, the file that is imported, and no
  other module is installed beside them (an editable install imports them from the tree itself).

    python tools/installed-matches-tree.py

Prints one line saying which, and exits with
  0  current: the installed package is this tree's;
  1  not importable, or built from other sources: install it (pip install .);
  2  installed editable from this tree, with an extension built from other sources: rebuild it
     in place (an install of its own would replace the editable one).
"""

from __future__ import annotations

import filecmp
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TREE_PACKAGE = ROOT / "python" / "planview"
STAMP = "source-stamp.txt"


def tree_stamp() -> str:
    """This tree's stamp, by the same CMake script as the build's."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / STAMP
        subprocess.run(
            [
                "cmake",
                f"-DPV_SOURCE_DIR={ROOT}",
                f"-DPV_OUTPUT={out}",
                "-P",
                str(ROOT / "cmake" / "planview_source_stamp.cmake"),
            ],
            check=True,
        )
        return out.read_text()


def package_files(directory: Path) -> set[str]:
    """The Python package's own files under directory, relative (no bytecode caches)."""
    return {
        p.relative_to(directory).as_posix()
        for p in directory.rglob("*")
        if p.is_file() and "__pycache__" not in p.parts and p.suffix in {".py", ".pyi", ".typed"}
    }


def main() -> int:
    try:
        import planview
        import planview._core
    except Exception as e:  # any failure to import means: not usable as it is
        print(f"planview is not importable ({type(e).__name__}: {e})")
        return 1
    python_dir = Path(planview.__file__).resolve().parent
    where = f"planview {getattr(planview, '__version__', '?')} at {python_dir}"
    editable_here = python_dir == TREE_PACKAGE.resolve()

    stamp_file = Path(planview._core.__file__).resolve().parent / STAMP
    if not stamp_file.is_file():
        print(f"{where} has no {STAMP}: built before the build recorded its sources")
        return 2 if editable_here else 1
    if stamp_file.read_text() != tree_stamp():
        print(f"{where}: its extension was built from other sources than this tree's")
        return 2 if editable_here else 1

    tree, installed = package_files(TREE_PACKAGE), package_files(python_dir)
    if tree != installed:
        print(f"{where}: its Python files differ from python/planview/ ({sorted(tree ^ installed)})")
        return 1
    changed = [f for f in sorted(tree) if not filecmp.cmp(TREE_PACKAGE / f, python_dir / f, shallow=False)]
    if changed:
        print(f"{where}: differs from python/planview/ in {', '.join(changed)}")
        return 1
    print(f"{where} is this tree's (sources {stamp_file.read_text().split('sources=')[1].strip()[:12]})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
