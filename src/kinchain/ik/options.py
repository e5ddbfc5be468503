"""IK options: one frozen dataclass per method, checked once when the request is made.

Each field carries its check in its metadata (``check(value, dof) -> value``); a solver's
options type lists exactly the options it takes, so an unknown name is refused with the list
of those it knows. The defaults instance of each type is built once.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np

from .. import _backend, _validate
from ..errors import InputError

Check = Callable[[Any, int], Any]
Opts = TypeVar("Opts", bound="Options")


def option(default: Any, check: Check, doc: str) -> Any:
    """A dataclass field with its check and a one-line description (for help and docs)."""
    return dataclasses.field(default=default, metadata={"check": check, "doc": doc})


def positive(name: str) -> Check:
    return lambda v, dof: _validate.real(v, name, positive=True)


def optional_positive(name: str) -> Check:
    return lambda v, dof: None if v is None else _validate.real(v, name, positive=True)


def count(name: str, lo: int) -> Check:
    """An integer in [lo, the kernel's budget bound]."""
    return lambda v, dof: _validate.integer(v, name, lo, _backend.IK_MAX_BUDGET)


def seed(v: Any, dof: int) -> int:
    return _validate.integer(v, "seed", 0)


def configuration(name: str) -> Check:
    def check(v: Any, dof: int) -> np.ndarray | None:
        if v is None:
            return None
        q = _validate.joints(v, dof, name)
        if q.shape != (dof,):
            raise InputError(f"{name} must be one configuration of shape ({dof},), got {q.shape}")
        q.setflags(write=False)
        return q

    return check


def boolean(name: str) -> Check:
    def check(v: Any, dof: int) -> bool:
        if not isinstance(v, (bool, np.bool_)):
            raise InputError(f"{name} must be True or False, got {v!r}")
        return bool(v)

    return check


def one_of(name: str, choices: tuple[str, ...]) -> Check:
    return lambda v, dof: _validate.choice(v, name, choices)


@dataclasses.dataclass(frozen=True)
class Options:
    """Base of the options types; subclasses declare their fields with :func:`option`."""

    method = ""  # the solver's name, for messages (set by each subclass)

    @classmethod
    def parse(cls: type[Opts], given: dict[str, Any], dof: int, also: tuple[str, ...] = ()) -> Opts:
        """The options ``given`` by the caller, checked; the shared defaults if none.
        ``also`` names options the request takes itself (for the message)."""
        if not given:
            return _defaults(cls)  # type: ignore[arg-type]
        key: tuple | None
        try:  # a control loop passes the same options every call: check them once
            key = (cls, dof, *given.items(), *map(type, given.values()))
            hit = _PARSED.get(key)
        except TypeError:  # an unhashable value (an array): not cached
            key = hit = None
        if hit is not None:
            return hit
        fields = _fields(cls)  # type: ignore[arg-type]
        unknown = sorted(set(given) - set(fields))
        if unknown:
            raise InputError(
                f"unknown IK option(s) {unknown} for method {cls.method!r}; its options are "
                f"{sorted([*fields, *also])}"
            )
        out = cls(**{k: fields[k].metadata["check"](v, dof) for k, v in given.items()})
        if key is not None and len(_PARSED) < PARSED_MAX:
            _PARSED[key] = out
        return out

    @classmethod
    def describe(cls) -> list[tuple[str, Any, str]]:
        """(name, default, description) of each option, for help texts and docs."""
        return [(f.name, f.default, f.metadata["doc"]) for f in _fields(cls).values()]  # type: ignore[arg-type]


PARSED_MAX = 1024  # distinct option sets remembered (options are immutable values)
_PARSED: dict[tuple, Any] = {}


@dataclasses.dataclass(frozen=True)
class Tolerances(Options):
    """The tolerances every IK method takes; success is judged against them."""

    tol_position: float = option(1e-6, positive("tol_position"), "position tolerance (m)")
    tol_rotation: float = option(
        1e-6, positive("tol_rotation"), "rotation tolerance (rad, full angle)"
    )


@functools.cache
def _fields(cls: type) -> dict[str, dataclasses.Field]:
    return {f.name: f for f in dataclasses.fields(cls)}


@functools.cache
def _defaults(cls: type[Opts]) -> Opts:
    return cls()
