"""The IK solver registry: each method is one module that registers a :class:`Solver`.

``Robot.ik``, the CLI's ``--method`` choices and help, and the docs' table all read it, so a
new method touches one file. Solvers work on the compiled :class:`kinchain.chain.Chain` and a
checked :class:`kinchain.ik.request.IKRequest`; they never validate again.
"""

from __future__ import annotations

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

    ``weights``: it takes per-axis weights; ``positions``: it takes position-only targets.
    """

    name: str
    summary: str
    options: type[Options]
    solve: Callable[[Chain, IKRequest], IKResult]
    weights: bool = True
    positions: bool = True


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
    """The registered method names: the default first, then in registration order."""
    return tuple(s.name for s in solvers())


def solvers() -> tuple[Solver, ...]:
    return tuple(sorted(_SOLVERS.values(), key=lambda s: s.name != DEFAULT))
