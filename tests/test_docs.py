"""The Python code blocks of the docs run as written, and print what they say they print.

Running: the python blocks of each page in PAGES run top to bottom, one namespace per page;
a block the page introduces with "Save this as `name`" is written to that file first, in a
fresh directory per page. Each top-level statement runs on its own with its standard output
captured; tracebacks name the page and its own line numbers.

Printed results: what a statement prints is written in the block as comments starting
`# -> `, either on the statement's line(s), `print(x)  # -> 0.35`, or on the comment lines
right after it, one `# -> ` per line (continuation lines too):

    print(res.success, res.iterations)   # a plain comment: prose, never checked
    # -> True 0

Every `# -> ` comment on a top-level statement's lines or directly after it belongs to that
statement (so `print(exc)  # -> ...` inside a try/except is the try's output), and the
statement's whole output is compared with them, joined. A `# -> ` comment that follows no
statement (a prose line in between) is an error. The comparison:

- whitespace runs match any whitespace, line breaks included (numpy pads and wraps arrays
  by their values), and none is needed just inside brackets (`[ 46.` is `[46.`);
- `...` matches anything, also nothing (doctest's ELLIPSIS): shorten long outputs with it;
- a number written with a decimal point or an exponent agrees with the printed one to the
  digits shown: within half a unit of its last written digit (`2.96e-10`: 0.005e-10), plus
  half a unit of the printed number's last digit when that shows as many digits or more (two
  roundings of one value differ by one unit), plus 1e-9 relative; two numbers both of
  magnitude <= 1e-9 always agree (residuals at machine precision vary between CPUs and SIMD
  paths);
- integers, True/False, names and all other text must match exactly.

Every print at top level or in a try, if or with block carries such a comment
(`test_every_print_states_its_output`). A print in a loop or a function body is exempt: it
prints once per pass, and its output is that of the top-level statement that runs it (a
`# -> ` after the loop or the call). An `if` that printed nothing did not run the prints it
holds (docs/trees.md's example-robot-data blocks, when that package is missing): its
expectations are not compared. A statement without `# -> ` that prints a markdown table
(docs/ik.md's measurement script) prints a table of its own page: the printed rows are the
page's, in order, the cells holding a time (`1.3 ms`) aside, as those vary between runs.

Every page with python blocks is in PAGES (the others have none: limitations, performance,
releasing, contributing). Not run in a page's namespace: docs/scale.md's LocalCluster block,
a script (its worker processes import the main module again), which a test saves and runs
in a fresh interpreter; its SLURM and SSH blocks, which need a cluster (they are parsed, and
held to the print rule). docs/viewer.md runs when the viewer extra (viser, trimesh) is
installed, docs/scale.md when dask.distributed is.
"""

from __future__ import annotations

import ast
import contextlib
import io
import os
import re
import subprocess
import sys
import tokenize
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PAGES = [
    "README.md",
    "docs/closed-forms.md",
    "docs/conventions.md",
    "docs/ik.md",
    "docs/robot-files.md",
    "docs/scale.md",
    "docs/trees.md",
    "docs/viewer.md",
]
NEEDS = {"docs/scale.md": ("dask.distributed",), "docs/viewer.md": ("viser", "trimesh")}
SCRIPT = 'if __name__ == "__main__":'  # a block that runs as a script, not in the page
NOT_RUN = ("SLURMCluster(", "SSHCluster(", SCRIPT)  # blocks parsed, not run in the page
BLOCK = re.compile(r"```(\w*)\n(.*?)```", flags=re.S)
SAVE = re.compile(r"Save this as\s+`([^`]+)`[^`]*:\s*$")  # the block right after it
ARROW = "# ->"

# A number: not inside a name (joint7, 6R) or a dotted version (1.0.3), nor before `...`.
NUMBER = r"(?<![\w.+-])[-+]?(?:\d+(?:\.(?!\.)\d*)?|\.\d+)(?:[eE][-+]?\d+)?(?![\w]|\.\d)"
PIECE = re.compile(rf"(?P<ellipsis>\.\.\.)|(?P<space> )|(?P<number>{NUMBER})|(?P<text>.)")
TINY = 1e-9  # two numbers both at most this small agree
RELATIVE = 1e-9  # slack for the binary rounding of a decimal figure
TIME = re.compile(r"[\d.]+ (?:s|ms|us|µs)")  # a table cell not compared


@dataclass(frozen=True)
class Step:
    """One fenced block of a page: python code to run, or a file to write (kind = its name)."""

    kind: str
    body: str
    line: int  # the page's line of the block's first line

    def code(self) -> str:
        """The block's code, shifted to the page's line numbers."""
        return "\n" * (self.line - 1) + self.body


def steps(text: str) -> list[Step]:
    """The page's blocks in order: python blocks to run, "Save this as" blocks to write."""
    out, end = [], 0
    for m in BLOCK.finditer(text):
        lang, body = m.groups()
        line = text.count("\n", 0, m.start(2)) + 1
        save = SAVE.search(text[end : m.start()])
        if save:
            out.append(Step(save.group(1), body, line))
        elif lang == "python":
            out.append(Step("python", body, line))
        end = m.end()
    return out


@dataclass(frozen=True)
class Arrow:
    """A `# -> ` comment: its line, its text after the arrow, and whether it is alone."""

    line: int
    text: str
    alone: bool  # nothing but the comment on its line


def arrows(code: str) -> dict[int, Arrow]:
    """The `# -> ` comments of the code, by line."""
    out = {}
    for tok in tokenize.generate_tokens(io.StringIO(code).readline):
        if tok.type == tokenize.COMMENT and tok.string.startswith(ARROW):
            text = tok.string[len(ARROW) :].removeprefix(" ")
            out[tok.start[0]] = Arrow(tok.start[0], text, not tok.line[: tok.start[1]].strip())
    return out


def attached(node: ast.stmt, found: dict[int, Arrow]) -> list[Arrow]:
    """The `# -> ` comments of a statement: on its lines, then the comment lines after it."""
    end = node.end_lineno or node.lineno
    own = [found[n] for n in range(node.lineno, end + 1) if n in found]
    while end + 1 in found and found[end + 1].alone:
        end += 1
        own.append(found[end])
    return own


def normal(text: str) -> str:
    """Whitespace runs as one space, none just inside brackets, none at the ends."""
    text = re.sub(r"\s+", " ", text).strip()
    return re.sub(r" ([\])}])", r"\1", re.sub(r"([\[({]) ", r"\1", text))


def _unit(figure: str) -> float:
    """The place value of a number's last written digit: 1e-12 for 2.5e-11, 1 for 46."""
    mantissa, _, exponent = figure.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 10.0 ** (int(exponent or 0) - decimals)


def _integer(figure: str) -> bool:
    return not re.search(r"[.eE]", figure)


def numbers_agree(written: str, printed: str) -> bool:
    """A number of the docs against a printed one, by the rules of the module docstring."""
    if _integer(written):
        return _integer(printed) and int(written) == int(printed)
    a, b = float(written), float(printed)
    if abs(a) <= TINY and abs(b) <= TINY:
        return True
    unit_a, unit_b = _unit(written), _unit(printed)
    tol = unit_a / 2 + (unit_b / 2 if unit_b <= unit_a else 0.0)
    return abs(a - b) <= tol + RELATIVE * max(abs(a), abs(b))


def mismatch(expected: str, printed: str) -> str | None:
    """None when the printed text is what the `# -> ` text says, else how it differs."""
    want, got = normal(expected), normal(printed)
    pieces = list(PIECE.finditer(want))
    pattern, figures = [], []
    for i, p in enumerate(pieces):
        if p.lastgroup == "ellipsis":
            pattern.append(".*?")
        elif p.lastgroup == "space":  # around `...` a space may be part of what it stands for
            near = {pieces[j].lastgroup for j in (i - 1, i + 1) if 0 <= j < len(pieces)}
            pattern.append(" ?" if "ellipsis" in near else " ")
        elif p.lastgroup == "number":
            pattern.append(f"({NUMBER})")
            figures.append(p.group())
        else:
            pattern.append(re.escape(p.group()))
    m = re.fullmatch("".join(pattern), got)
    if m is None:
        return "the printed text differs"
    for written, shown in zip(figures, m.groups()):
        if not numbers_agree(written, shown):
            return f"{shown} is printed where the page says {written}"
    return None


def cells(line: str) -> tuple[str, ...]:
    """A markdown table row's cells, a time (`1.3 ms`) as `*`."""
    row = (c.strip() for c in line.strip().strip("|").split("|"))
    return tuple("*" if TIME.fullmatch(c) else c for c in row)


def check_table(page: str, text: str, printed: str) -> None:
    """A printed markdown table is one of the page's own: the same rows in order, times aside."""
    rows = [cells(line) for line in printed.splitlines() if line.startswith("|")]
    if not rows:
        return
    ours = [cells(line) for line in text.splitlines() if line.startswith("|")]
    n = len(rows)
    if any(ours[k : k + n] == rows for k in range(len(ours) - n + 1)):
        return
    stale = [" | ".join(r) for r in rows if r not in ours] or ["(its rows in another order)"]
    msg = f"{page}: the printed table is not the page's; printed rows not in it:"
    pytest.fail("\n".join([msg, *stale]), pytrace=False)


def run_page(page: str, text: str, tmp_path: Path) -> None:
    """Write the page's files and run its blocks in one namespace, checking each `# -> `."""
    namespace: dict = {"__name__": "__docs__"}
    for i, step in enumerate(steps(text)):
        if step.kind != "python":
            (tmp_path / step.kind).write_text(step.body)
            continue
        if any(marker in step.body for marker in NOT_RUN):
            continue
        code = step.code()
        found = arrows(code)
        claimed: set[int] = set()
        for node in ast.parse(code).body:
            want = attached(node, found)
            claimed.update(a.line for a in want)
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                exec(compile(ast.Module(body=[node], type_ignores=[]), page, "exec"), namespace)
            printed = out.getvalue()
            if not want:
                check_table(page, text, printed)
            elif printed or not isinstance(node, ast.If):
                expected = "\n".join(a.text for a in want)
                why = mismatch(expected, printed)
                if why:
                    pytest.fail(
                        f"{page}, block {i + 1}, line {want[0].line}: {why}\n"
                        f"expected:\n{expected}\nprinted:\n{printed}",
                        pytrace=False,
                    )
        orphans = sorted(set(found) - claimed)
        assert not orphans, f"{page}, block {i + 1}: `# ->` on lines {orphans} follows no statement"


def prints_to_state(nodes: list[ast.stmt]) -> Iterator[ast.stmt]:
    """The print statements that run once: at top level, in try, if and with blocks."""
    for node in nodes:
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Call):
            if isinstance(node.value.func, ast.Name) and node.value.func.id == "print":
                yield node
        elif isinstance(node, (ast.Try, ast.If, ast.With)):
            yield from prints_to_state(node.body)
            yield from prints_to_state(getattr(node, "orelse", []))
            for handler in getattr(node, "handlers", []):
                yield from prints_to_state(handler.body)
            yield from prints_to_state(getattr(node, "finalbody", []))


def unstated_prints(text: str) -> list[int]:
    """The page lines of the prints (run once) that carry no `# -> ` output."""
    missing = []
    for step in steps(text):
        if step.kind == "python":
            code = step.code()
            found = arrows(code)
            nodes = prints_to_state(ast.parse(code).body)
            missing += [node.lineno for node in nodes if not attached(node, found)]
    return missing


@pytest.mark.parametrize("page", PAGES)
def test_the_code_blocks_of_the_page_run_and_print_what_they_say(page, tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    for module in NEEDS.get(page, ()):
        pytest.importorskip(module)
    monkeypatch.chdir(tmp_path)  # a block may write a file
    monkeypatch.setenv("MPLBACKEND", "Agg")
    text = (REPO / page).read_text()
    assert any(s.kind == "python" for s in steps(text)), f"{page} has no python blocks"
    run_page(page, text, tmp_path)


@pytest.mark.parametrize("page", PAGES)
def test_every_print_states_its_output(page):
    missing = unstated_prints((REPO / page).read_text())
    assert not missing, f"{page}: print without a `# -> ` output on lines {missing}"


def test_the_local_cluster_example_runs_as_a_script(tmp_path):
    """docs/scale.md's LocalCluster block, saved as a file, runs in a fresh interpreter: a
    real cluster of 2 worker processes of 1 thread each, which import this checkout."""
    pytest.importorskip("dask.distributed")
    [script] = [s for s in steps((REPO / "docs/scale.md").read_text()) if SCRIPT in s.body]
    path = tmp_path / "solve.py"
    path.write_text(script.body)
    env = dict(os.environ)
    paths = [str(REPO / "src")] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
    env["PYTHONPATH"] = os.pathsep.join(paths)
    proc = subprocess.run(
        [sys.executable, str(path)], cwd=tmp_path, env=env, capture_output=True, text=True,
        timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, f"solve.py failed:\n{proc.stdout}\n{proc.stderr}"
    expected = "\n".join(a.text for _, a in sorted(arrows(script.body).items()))
    assert expected, "the script states no output"
    why = mismatch(expected, proc.stdout)
    assert why is None, f"docs/scale.md's script: {why}\nexpected:\n{expected}\n{proc.stdout}"


def test_every_page_with_python_blocks_is_run():
    pages = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
    ours = {p.relative_to(REPO).as_posix() for p in pages if "```python" in p.read_text()}
    assert ours == set(PAGES), f"pages with python blocks not in PAGES: {ours - set(PAGES)}"


def test_every_file_a_page_introduces_is_saved_before_it_is_used():
    """The "Save this as" convention is read: robot-files.md's five files are found."""
    names = [s.kind for s in steps((REPO / "docs/robot-files.md").read_text())]
    files = [n for n in names if n != "python"]
    assert files == ["two_link.toml", "scara.toml", "scara_modified.toml", "biped.toml",
                     "two_link.urdf"]  # fmt: skip


# The checker itself, on synthetic text.


@pytest.mark.parametrize(
    ("expected", "printed"),
    [
        ("True 0 2.5e-16 3.5e-16 converged", "True 0 2.498001805406602e-16 0.0 converged"),
        ("2.19 2.14", "2.1949239513458596 2.1439549243607994"),  # to the digits shown
        ("0.0067 mm", "0.0068 mm"),  # two roundings of one value: one unit apart
        ("[ True  True False]", "[True True\nFalse]"),  # whitespace, line breaks, brackets
        ("IKResult(success=True, ..., q=[...])", "IKResult(success=True, it=0, q=[1.0, 2.0])"),
        ("{'converged': 2...}", "{'converged': 2}"),  # `...` also matches nothing
        ("http://127.0.0.1:...", "http://127.0.0.1:49477"),
    ],
)
def test_the_checker_takes_what_agrees(expected, printed):
    assert mismatch(expected, printed) is None


@pytest.mark.parametrize(
    ("expected", "printed", "why"),
    [
        ("2.36 2.14", "2.1949239513458596 2.1439549243607994", "2.19"),  # a wrong figure
        ("0.54", "0.5", "0.5 is printed where the page says 0.54"),  # the printed is coarser
        ("True 5 converged", "True 0 converged", "0 is printed where the page says 5"),
        ("8", "8.0", "8.0 is printed"),  # integers match exactly
        ("2.5e-16", "3e-09", "3e-09"),  # only both tiny agree
        ("True converged", "True stalled", "the printed text differs"),  # a wrong word
        ("quadruped:FR_foot [0 1 2]\n(1000, 4)", "quadruped:FR_foot [0 1 2]\n", "differs"),
        ("joint7 6R", "joint8 6R", "differs"),  # digits in names are text
    ],
)
def test_the_checker_refuses_what_differs(expected, printed, why):
    assert why in (mismatch(expected, printed) or "")


def test_a_page_whose_print_differs_fails_naming_page_block_and_line(tmp_path):
    page = "Text.\n\n```python\nx = 2\ntry:\n    1 / 0\nexcept ZeroDivisionError as exc:\n"
    page += "    print(exc)  # -> division by zero\nprint(x + 1)\n# -> 4\n```\n"
    with pytest.raises(pytest.fail.Exception) as info:
        run_page("synthetic.md", page, tmp_path)
    assert str(info.value).startswith("synthetic.md, block 1, line 10: 3 is printed")
    run_page("synthetic.md", page.replace("# -> 4", "# -> 3"), tmp_path)


def test_an_arrow_after_prose_follows_no_statement(tmp_path):
    page = "```python\nprint(1)\n# one, as said\n# -> 1\n```\n"
    with pytest.raises(AssertionError, match=r"lines \[4\] follows no statement"):
        run_page("synthetic.md", page, tmp_path)


def test_a_print_without_an_arrow_is_found_unless_in_a_loop():
    page = "```python\nprint(1)  # -> 1\nif True:\n    print(2)\nfor i in range(2):\n"
    page += "    print(i)\ntry:\n    print(3)\nexcept ValueError:\n    pass\n```\n"
    assert unstated_prints(page) == [4, 8]


def test_a_printed_table_must_be_the_pages(tmp_path):
    rows = "| arm | solved | time |\n|---|---|---|\n| ur5 | 100.0% | 1.3 ms |\n"
    code = "print('| arm | solved | time |\\n|---|---|---|\\n| ur5 | 99.5% | 2.0 ms |')"
    page = f"{rows}\n```python\n{code}\n```\n"
    with pytest.raises(pytest.fail.Exception, match=r"ur5 \| 99.5% \| \*"):
        run_page("synthetic.md", page, tmp_path)
    run_page("synthetic.md", page.replace("99.5%", "100.0%"), tmp_path)  # times aside
