"""The source distribution holds everything a build needs, and installs and runs elsewhere.

``python -m build --sdist`` of this checkout, its file list checked (every C source and
header, LICENSE, the robot files, ``py.typed``), then ``pip install`` of the archive into a
fresh venv with build isolation (so a build dependency missing from pyproject.toml fails
here, as it would for a user; pip fetches setuptools and numpy from the index) and FK run
from another folder. About a minute; skipped when the ``build`` package (test extra) is
missing.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tarfile
import tomllib
import venv
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
TIMEOUT = 600  # seconds: a C build on a loaded 2-core machine plus downloads

pytestmark = pytest.mark.packaging


def _run(cmd: list[str], cwd: Path) -> str:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # not this checkout
    done = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=TIMEOUT)
    assert done.returncode == 0, f"{cmd} failed:\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done.stdout


@pytest.fixture(scope="module")
def sdist(tmp_path_factory: pytest.TempPathFactory) -> Path:
    # build.env, not build: a build/ folder of compiled objects would import as a namespace
    pytest.importorskip("build.env", reason="building the sdist needs `build` (test extra)")
    out = tmp_path_factory.mktemp("dist")
    _run([sys.executable, "-m", "build", "--sdist", "--outdir", str(out), str(REPO)], REPO)
    (archive,) = out.glob("kinchain-*.tar.gz")
    return archive


def test_sdist_holds_sources_headers_license_and_data(sdist: Path):
    with tarfile.open(sdist) as tar:
        names = {n.split("/", 1)[1] for n in tar.getnames() if "/" in n}
    c_dir = REPO / "src" / "kinchain" / "_c"
    wanted = {
        f"src/kinchain/_c/{p.relative_to(c_dir).as_posix()}"
        for p in c_dir.rglob("*")
        if p.suffix in (".c", ".h")
    }
    for folder in ("robots", "trees"):
        files = (REPO / "src" / "kinchain" / folder).glob("*.toml")
        wanted |= {f"src/kinchain/{folder}/{p.name}" for p in files}
    wanted |= {"LICENSE", "setup.py", "pyproject.toml", "src/kinchain/py.typed"}
    assert sorted(wanted - names) == []


def test_every_c_source_and_header_is_built_and_a_dependency_of_the_build():
    """setup.py lists each .c file (the kernels and, in py/, their bindings) as a source and
    each header as a dependency (an edited header then rebuilds the extension), and names
    none that is missing."""
    text = (REPO / "setup.py").read_text()
    listed = {
        kind: set(re.findall(r'"([\w/]+)"', re.search(rf"{kind} = \((.*?)\)", text, re.S)[1]))
        for kind in ("SOURCES", "HEADERS")
    }
    c_dir = REPO / "src" / "kinchain" / "_c"

    def stems(pattern: str) -> set[str]:
        return {p.relative_to(c_dir).with_suffix("").as_posix() for p in c_dir.rglob(pattern)}

    assert listed["SOURCES"] == stems("*.c")
    assert listed["HEADERS"] == stems("*.h")


def test_sdist_installs_in_a_fresh_venv_and_runs_fk(sdist: Path, tmp_path: Path):
    env = tmp_path / "venv"
    venv.create(env, with_pip=True)
    python = env / ("Scripts/python.exe" if sys.platform == "win32" else "bin/python")
    pip = [str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check"]
    _run([*pip, str(sdist)], tmp_path)
    code = (
        "import kinchain; r = kinchain.load('minibot7r'); T = r.fk(r.home); "
        "print(kinchain.__file__); print(T[2, 3]); print(kinchain.load_tree('quadruped').dof)"
    )
    where, z, dof = _run([str(python), "-c", code], tmp_path).split()
    assert Path(where).is_relative_to(env), where  # the installed copy, not this checkout
    assert float(z) < 0  # minibot-7R hangs below its base
    assert dof == "12"  # the built-in tree's file is installed too


def _extra_names(group: str) -> set[str]:
    """The distribution names an optional-dependency group of pyproject.toml asks for."""
    extras = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    specs = extras["optional-dependencies"][group]
    return {re.match(r"[A-Za-z0-9._-]+", s)[0].lower().replace("_", "-") for s in specs}


def test_the_tools_of_the_suite_are_pinned_and_both_test_commands_use_the_pins():
    """constraints.txt pins, with ==, every tool the test, bench and viewer extras name; the
    README's test command and .ci/run both install with ``-c constraints.txt``; the run-time
    requirement stays a range."""
    pins = {}
    for line in (REPO / "constraints.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, _, version = line.partition("==")
            assert version, f"constraints.txt: {line!r} is not a pin (name==version)"
            pins[name.lower().replace("_", "-")] = version
    wanted = set().union(*(_extra_names(g) for g in ("test", "bench", "viewer", "plot")))
    assert wanted <= set(pins), f"not pinned: {sorted(wanted - set(pins))}"
    assert "kinchain" not in pins
    readme = (REPO / "README.md").read_text()
    test_command = next(line for line in readme.splitlines() if "python3 -m pytest" in line)
    assert "-c constraints.txt" in test_command and ".[test,bench,viewer]" in test_command
    assert "-c constraints.txt" in (REPO / ".ci" / "run").read_text()
    runtime = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["dependencies"]
    assert all("==" not in spec for spec in runtime)
