"""One C contract: kinchain/_ckernels.pyi declares exactly what the compiled module registers.

The stub is read with ``ast``: its functions (positional parameters, which have defaults)
and its annotated constants. The module is the live kinchain._ckernels: its callables, whose
docstrings (module.c's method table) open with their signature ``name(a, b[, c])``, and the
constants its families registered.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import kinchain
from kinchain import _ckernels

STUB = Path(kinchain.__file__).with_name("_ckernels.pyi")
TYPES = {"int": int, "float": float, "dict": dict}


def stub_functions(tree: ast.Module) -> dict[str, tuple[list[str], int]]:
    """name -> (positional parameter names, how many are required)."""
    out = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            params = [a.arg for a in node.args.posonlyargs + node.args.args]
            out[node.name] = (params, len(params) - len(node.args.defaults))
    return out


def stub_constants(tree: ast.Module) -> dict[str, str]:
    """name -> the name of its annotated type (int, float, dict)."""
    out = {}
    for node in tree.body:
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            ann = node.annotation
            base = ann.value if isinstance(ann, ast.Subscript) else ann
            assert isinstance(base, ast.Name), ast.dump(ann)
            out[node.target.id] = base.id
    return out


def doc_signature(name: str, doc: str) -> tuple[list[str], int]:
    """The parameter names of the signature ``name(a (shape), b[, c, d])`` that opens doc,
    and how many come before the optional ones (in brackets)."""
    assert doc.startswith(name + "("), f"{name}'s docstring does not open with {name}(...)"
    depth, kept = 0, []
    for c in doc[len(name) :]:
        if c == "(":
            depth += 1
        elif c == ")":
            depth -= 1
            if depth == 0:
                break
        elif depth == 1:  # the shapes, (..., n), are dropped
            kept.append(c)
    required, _, optional = "".join(kept).partition("[")

    def names(part: str) -> list[str]:
        return [w.split()[0] for w in part.replace("]", "").split(",") if w.strip()]

    return names(required) + names(optional), len(names(required))


def live_module() -> tuple[dict[str, object], dict[str, object]]:
    names = [n for n in dir(_ckernels) if not n.startswith("__")]
    functions = {n: getattr(_ckernels, n) for n in names if callable(getattr(_ckernels, n))}
    constants = {n: getattr(_ckernels, n) for n in names if n not in functions}
    return functions, constants


@pytest.fixture(scope="module")
def stub() -> ast.Module:
    return ast.parse(STUB.read_text())


def test_the_stub_declares_exactly_the_registered_functions(stub):
    functions, _ = live_module()
    assert sorted(stub_functions(stub)) == sorted(functions)


def test_the_stub_declares_exactly_the_registered_constants_with_their_types(stub):
    _, constants = live_module()
    declared = stub_constants(stub)
    assert sorted(declared) == sorted(constants)
    for name, kind in declared.items():
        value = constants[name]
        assert type(value) is TYPES[kind], f"{name} is {type(value).__name__}, declared {kind}"


def test_each_function_has_the_stub_signature_in_its_docstring(stub):
    functions, _ = live_module()
    for name, (params, required) in stub_functions(stub).items():
        doc = functions[name].__doc__ or ""
        assert doc_signature(name, doc) == (params, required), f"{name}: {doc}"


def test_each_function_refuses_one_argument_more_than_the_stub_allows(stub):
    functions, _ = live_module()
    for name, (params, required) in stub_functions(stub).items():
        with pytest.raises(TypeError):
            functions[name](*[None] * (len(params) + 1))
        if required:
            with pytest.raises(TypeError):
                functions[name](*[None] * (required - 1))


def test_the_doc_signature_reader_sees_shapes_and_optional_parameters():
    sig = doc_signature("jacobian", "jacobian(params, q (..., n)[, link, point (3,), local]) ->")
    assert sig == (["params", "q", "link", "point", "local"], 2)
    assert doc_signature("threads", "threads() -> n") == ([], 0)
