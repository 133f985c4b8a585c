"""mkdocs hooks of planview's site (mkdocs.yml names this file under ``hooks``).

The pages in docs/ link to documents outside it, such as ``../BENCHMARKS.md``; a repository browser
follows such links, mkdocs does not. These hooks put those documents on the site too:

- ``on_config`` adds a "Project" section to the navigation with the repository documents of
  ``PROJECT_PAGES`` that exist.
- ``on_files`` copies every repository file outside docs/ that a page links to, and those documents,
  to ``repo/<its path>`` in the site. The links of a copied page are followed too, so the images of
  BENCHMARKS.md come along. Copied pages outside the "Project" section are left out of the
  navigation on purpose.
- ``on_page_markdown`` rewrites each such link to the copy; a link from a copied page back into
  docs/ goes to the page itself.

A link to a file that does not exist is left as it is, and ``mkdocs build --strict`` reports it.
"""

from __future__ import annotations

import posixpath
import re
from pathlib import Path
from typing import Any

from mkdocs.structure.files import File, Files, InclusionLevel

REPO = Path(__file__).resolve().parent.parent
DOCS_DIR = "docs"
#: Where the copies of repository files go in the site.
MIRROR = "repo"
#: Repository documents shown in the navigation's "Project" section, by title.
PROJECT_PAGES = {
    "HACKING.md": "Hacking on planview",
    "BENCHMARKS.md": "Benchmarks",
    "CHANGELOG.md": "Changelog",
    "examples/mpv_policy/README.md": "Example: the MPV policy",
}
#: The target of a Markdown link or image, or of an HTML src or href attribute.
LINK = re.compile(r"(?P<lead>\]\(|(?:src|href)=\")(?P<target>[^)\"\s]+)")
FENCE = re.compile(r"^(```|~~~)", re.M)


def _split_target(target: str) -> tuple[str, str] | None:
    """(path, anchor) of a relative link; None for external, absolute and anchor-only links."""
    if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", target) or target.startswith(("/", "#")):
        return None
    path, sep, anchor = target.partition("#")
    return path, sep + anchor


def _outside_code(markdown: str) -> list[tuple[bool, str]]:
    """The markdown in pieces, each marked True when it is outside fenced code blocks."""
    pieces, inside, start = [], False, 0
    for fence in FENCE.finditer(markdown):
        pieces.append((not inside, markdown[start : fence.start()]))
        inside, start = not inside, fence.start()
    pieces.append((not inside, markdown[start:]))
    return pieces


def _links(markdown: str) -> list[str]:
    return [m["target"] for outside, text in _outside_code(markdown) if outside for m in LINK.finditer(text)]


def _repo_path(src_uri: str) -> str:
    """The repository path of a site file: docs/<uri>, or the original of a copy."""
    if src_uri.startswith(MIRROR + "/"):
        return src_uri[len(MIRROR) + 1 :]
    return posixpath.join(DOCS_DIR, src_uri)


def _site_uri(repo_path: str) -> str:
    """Where a repository file is in the site: docs/ files as they are, the rest in the mirror."""
    if repo_path.startswith(DOCS_DIR + "/"):
        return repo_path[len(DOCS_DIR) + 1 :]
    return posixpath.join(MIRROR, repo_path)


def _resolve(repo_path: str, link_path: str) -> str:
    return posixpath.normpath(posixpath.join(posixpath.dirname(repo_path), link_path))


def on_config(config: Any) -> Any:
    pages = [{title: f"{MIRROR}/{path}"} for path, title in PROJECT_PAGES.items() if (REPO / path).is_file()]
    if pages and config["nav"] is not None:
        config["nav"].append({"Project": pages})
    return config


def on_files(files: Files, config: Any) -> Files:
    project = [path for path in PROJECT_PAGES if (REPO / path).is_file()]
    copied = set(project)
    todo = [_repo_path(f.src_uri) for f in files.documentation_pages()] + project
    while todo:
        page = todo.pop()
        for target in _links((REPO / page).read_text(encoding="utf-8")):
            split = _split_target(target)
            if split is None or not split[0]:
                continue
            path = _resolve(page, split[0])
            if path.startswith(("..", DOCS_DIR + "/")) or path in copied or not (REPO / path).is_file():
                continue
            copied.add(path)
            if path.endswith(".md"):
                todo.append(path)
    for path in sorted(copied):
        # Pages outside the "Project" section are linked, not listed: no warning for their absence.
        inclusion = InclusionLevel.INCLUDED if path in PROJECT_PAGES else InclusionLevel.NOT_IN_NAV
        files.append(
            File.generated(config, f"{MIRROR}/{path}", abs_src_path=str(REPO / path), inclusion=inclusion)
        )
    return files


def on_page_markdown(markdown: str, page: Any, config: Any, files: Files) -> str:
    here = page.file.src_uri
    repo_here = _repo_path(here)

    def rewrite(m: re.Match[str]) -> str:
        split = _split_target(m["target"])
        if split is None or not split[0]:
            return m[0]
        path = _resolve(repo_here, split[0])
        if path.startswith("..") or not (REPO / path).exists():
            return m[0]
        uri = _site_uri(path)
        if files.get_file_from_path(uri) is None:
            return m[0]
        relative = posixpath.relpath(uri, posixpath.dirname(here) or ".")
        return m["lead"] + relative + split[1]

    return "".join(LINK.sub(rewrite, text) if outside else text for outside, text in _outside_code(markdown))
