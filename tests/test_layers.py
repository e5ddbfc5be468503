"""The house has floors: kinchain's Python modules import each other without a circle.

Every import counts, at the top of a file, inside a function or under TYPE_CHECKING: a
circle that only type checkers follow is still two modules that cannot be read apart.
Importing a package counts as an import of its ``__init__``; the implicit import of a
module's parent packages does not.
"""

from __future__ import annotations

import ast
from pathlib import Path

import kinchain

SRC = Path(kinchain.__file__).parent


def module_name(path: Path) -> str:
    parts = ["kinchain", *path.relative_to(SRC).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph() -> dict[str, set[str]]:
    """Module -> the kinchain modules it imports (packages as their ``__init__``)."""
    paths = {module_name(p): p for p in SRC.rglob("*.py")}
    graph: dict[str, set[str]] = {name: set() for name in paths}
    for name, path in paths.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[: len(package.split(".")) - node.level + 1]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                for alias in node.names:
                    sub = f"{target}.{alias.name}"
                    folder = SRC.joinpath(*sub.split(".")[1:-1])
                    if sub not in paths and any(folder.glob(f"{alias.name}.*")):
                        continue  # the compiled kernels: a module, but not a Python file
                    graph[name].add(sub if sub in paths else target)
            elif isinstance(node, ast.Import):
                graph[name].update(a.name for a in node.names)
        graph[name] = {t for t in graph[name] if t in paths and t != name}
    return graph


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            part = []
            while True:
                w = stack.pop()
                part.append(w)
                if w == v:
                    break
            if len(part) > 1:
                found.append(sorted(part))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_finder_of_circles_finds_one():
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert circles({"a": {"b"}, "b": set()}) == []


def test_the_graph_sees_imports_inside_functions_and_under_type_checking():
    graph = import_graph()
    assert "kinchain.ik.tree" in graph["kinchain.tree"]  # Tree.ik's solver
    assert "kinchain.io.urdf" in graph["kinchain.io.loading"]  # imported inside load()


def test_no_module_of_kinchain_is_on_an_import_circle():
    assert circles(import_graph()) == []


def test_the_model_never_imports_what_is_built_on_it():
    """robot and tree sit below io, cli, viewer, plot, reach and dask; ik below them all."""
    graph = import_graph()
    above = ("kinchain.io", "kinchain.cli", "kinchain.viewer", "kinchain.plot", "kinchain.reach",
             "kinchain.dask", "kinchain.diffkin")  # fmt: skip
    for model in ("kinchain.robot", "kinchain.tree", "kinchain.chain"):
        assert not {t for t in graph[model] if t.startswith(above)}, model
    for name, targets in graph.items():
        if name.startswith("kinchain.ik"):
            assert not {t for t in targets if t in ("kinchain.robot", "kinchain.tree")}, name


def test_the_c_kernels_know_nothing_of_python():
    """Only the bindings in _c/py include Python.h or numpy; the kernels are plain C."""
    kernels = sorted((SRC / "_c").glob("*.[ch]"))
    assert len(kernels) >= 10
    for path in kernels:
        text = path.read_text()
        for header in ("Python.h", "numpy/", "PyObject"):
            assert header not in text, f"{path.name} mentions {header}"
    bindings = sorted((SRC / "_c" / "py").glob("*.c"))
    assert any("Python.h" in p.read_text() for p in SRC.joinpath("_c", "py").glob("*.h"))
    assert {p.name for p in bindings} >= {"module.c", "convert.c"}
