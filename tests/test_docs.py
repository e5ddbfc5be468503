"""The Python code blocks of the docs run as written, top to bottom, one namespace per page
(pages whose blocks need files, a cluster or a scheduler of their own are left out)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PAGES = ["README.md", "docs/closed-forms.md", "docs/conventions.md", "docs/ik.md", "docs/trees.md"]


@pytest.mark.parametrize("page", PAGES)
def test_the_code_blocks_of_the_page_run(page, tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    monkeypatch.chdir(tmp_path)  # a block may write a file
    monkeypatch.setenv("MPLBACKEND", "Agg")
    blocks = re.findall(r"```python\n(.*?)```", (REPO / page).read_text(), flags=re.S)
    assert blocks, f"{page} has no python blocks"
    namespace: dict = {"__name__": "__docs__"}
    for i, block in enumerate(blocks):
        exec(compile(block, f"{page}, python block {i + 1}", "exec"), namespace)
