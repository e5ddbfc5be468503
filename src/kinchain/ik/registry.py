"""The IK solver registry: each method is one module that registers a :class:`Solver`.

``Robot.ik`` (its docstring too), the CLI's ``--method`` choices and help, the viewer's
menu and the docs' table all read it. A new method touches exactly:

- one new module ``kinchain/ik/<name>.py``: its options type (a subclass of
  :class:`kinchain.ik.options.Options`), its ``solve(chain, request) -> IKResult`` and one
  ``register(Solver(name, summary, options, solve, rank=...))`` call at import. Nothing
  else imports it: ``kinchain/ik/__init__.py`` imports every module of the package, so each
  registers itself whatever the order of the imports;
- its test (``tests/test_ik_<name>.py``);
- the docs' method table (docs/ik.md, one row; ``tests/test_ik_layer.py`` checks it lists
  exactly the registered methods, in order).

The order of every listing is the solvers' ``rank`` (the default method first), never the
order of registration. Solvers work on the compiled :class:`kinchain.chain.Chain` and a
checked :class:`kinchain.ik.request.IKRequest`; they never validate again.
"""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..errors import InputError
from .options import Options

if TYPE_CHECKING:
    from ..chain import Chain
    from .request import IKRequest
    from .result import IKResult


@dataclass(frozen=True, eq=False)  # one instance per method: hashed by identity, at no cost
class Solver:
    """One IK method: its name, a one-line summary, its options type and its solve function.

    ``weights``: it takes per-axis weights; ``positions``: it takes position-only targets;
    ``rank``: its place in the listings (lower first, then by name; the default first).
    """

    name: str
    summary: str
    options: type[Options]
    solve: Callable[[Chain, IKRequest], IKResult]
    weights: bool = True
    positions: bool = True
    rank: int = 100


_SOLVERS: dict[str, Solver] = {}


def register(solver: Solver) -> Solver:
    """Add a solver under its name (a name is registered once)."""
    if solver.name in _SOLVERS:
        raise ValueError(f"IK method {solver.name!r} is registered already")
    _SOLVERS[solver.name] = solver
    return solver


def get(method: object) -> Solver:
    """The solver registered as ``method``; an InputError naming the methods otherwise."""
    solver = _SOLVERS.get(method) if isinstance(method, str) else None
    if solver is None:
        raise InputError(f"unknown IK method {method!r}; choose one of {list(methods())}")
    return solver


DEFAULT = "auto"  # Robot.ik's default method, listed first


def methods() -> tuple[str, ...]:
    """The registered method names: the default first, then by rank (and name)."""
    return tuple(s.name for s in solvers())


def solvers() -> tuple[Solver, ...]:
    """The registered solvers, in the order of :func:`methods`."""
    return tuple(sorted(_SOLVERS.values(), key=lambda s: (s.name != DEFAULT, s.rank, s.name)))


def listing(indent: str, width: int = 92) -> str:
    """The registered methods as an RST list in the order of :func:`methods`, one item per
    method (``- "name": summary``), wrapped to ``width`` and indented by ``indent``;
    :meth:`kinchain.Robot.ik`'s docstring is built with it."""
    wrap = textwrap.TextWrapper(width, initial_indent=indent, subsequent_indent=indent + "  ")
    return "\n".join(wrap.fill(f'- ``"{s.name}"``: {s.summary}') for s in solvers())
