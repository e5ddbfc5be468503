"""Every error kinchain raises on purpose derives from :class:`KinchainError`.

Catch ``KinchainError`` to handle them all; the subclasses also derive from the
built-in exception a caller would otherwise expect (``ValueError``, ``KeyError``),
so generic handlers keep working.
"""

from __future__ import annotations

__all__ = [
    "InputError",
    "KinchainError",
    "NoSphericalWristError",
    "RobotFileError",
    "UnknownRobotError",
    "UnreachableError",
    "ViewerUnavailableError",
]


class KinchainError(Exception):
    """Base class of every error raised on purpose by kinchain."""


class InputError(KinchainError, ValueError):
    """An argument has the wrong shape, type or value (NaN, inf, out of range)."""


class UnknownRobotError(KinchainError, KeyError):
    """A robot name that is neither a built-in robot nor an existing file."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class RobotFileError(KinchainError, ValueError):
    """A robot description (TOML or URDF) that cannot be read; says file, line and fix."""


class UnreachableError(KinchainError, ValueError):
    """Deprecated: no kinchain function raises it since 0.2 (a target out of reach gives NaN
    branches, or an IKResult whose success is False); kept one release for code that
    catches it."""


class NoSphericalWristError(KinchainError, ValueError):
    """The decoupled IK was asked of a chain whose last three axes do not intersect."""


class ViewerUnavailableError(KinchainError, ImportError):
    """viser or trimesh, which the viewer needs, is not installed (the ``viewer`` extra)."""
