"""The viewer is an extra: ``import kinchain`` never loads it, and without viser the error
names the extra (these run whether viser is installed or not)."""

from __future__ import annotations

import subprocess
import sys

import pytest

import kinchain


def test_import_kinchain_loads_no_viewer_dependency():
    code = "import sys, kinchain; print('viser' in sys.modules, 'trimesh' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_without_viser_the_error_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "viser", None)
    with pytest.raises(kinchain.KinchainError, match=r"pip install 'kinchain\[viewer\]'"):
        kinchain.view(kinchain.load("planar2r"))


def test_cli_without_viser_prints_one_line_and_exits_2():
    code = "import sys; sys.modules['viser'] = None; from kinchain.cli import main; "
    code += "sys.exit(main(['view', 'planar2r']))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [
        "kinchain: error: the viewer needs viser and trimesh (viser is not installed): "
        "pip install 'kinchain[viewer]'"
    ]
