"""The Python code blocks of the docs run as written, top to bottom, one namespace per page;
a block the page introduces with "Save this as `name`" is written to that file first, in a
fresh directory per page (pages needing a cluster or a scheduler of their own are left out)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PAGES = [
    "README.md",
    "docs/closed-forms.md",
    "docs/conventions.md",
    "docs/ik.md",
    "docs/robot-files.md",
    "docs/trees.md",
]
BLOCK = re.compile(r"```(\w*)\n(.*?)```", flags=re.S)
SAVE = re.compile(r"Save this as\s+`([^`]+)`[^`]*:\s*$")  # the block right after it


def steps(text: str) -> list[tuple[str, str]]:
    """The page's blocks in order: ("python", code) to run, ("file name", text) to write."""
    out, end = [], 0
    for m in BLOCK.finditer(text):
        lang, body = m.groups()
        save = SAVE.search(text[end : m.start()])
        if save:
            out.append((save.group(1), body))
        elif lang == "python":
            out.append(("python", body))
        end = m.end()
    return out


@pytest.mark.parametrize("page", PAGES)
def test_the_code_blocks_of_the_page_run(page, tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    monkeypatch.chdir(tmp_path)  # a block may write a file
    monkeypatch.setenv("MPLBACKEND", "Agg")
    todo = steps((REPO / page).read_text())
    assert any(kind == "python" for kind, _ in todo), f"{page} has no python blocks"
    namespace: dict = {"__name__": "__docs__"}
    for i, (kind, body) in enumerate(todo):
        if kind != "python":
            (tmp_path / kind).write_text(body)
            continue
        exec(compile(body, f"{page}, block {i + 1}", "exec"), namespace)


def test_every_file_a_page_introduces_is_saved_before_it_is_used():
    """The "Save this as" convention is read: robot-files.md's five files are found."""
    names = [kind for kind, _ in steps((REPO / "docs/robot-files.md").read_text())]
    files = [n for n in names if n != "python"]
    assert files == ["two_link.toml", "scara.toml", "scara_modified.toml", "biped.toml",
                     "two_link.urdf"]  # fmt: skip
