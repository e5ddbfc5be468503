"""Inverse kinematics: every branch of a closed form, and the registered solvers.

The one way to every branch of a robot's closed form is :func:`solve_all` (an
:class:`IKBranches`; a 7R arm's given a :class:`Redundancy`: its arm angle, see
:func:`arm_angle`, or a locked joint). The lecture's and the report's closed forms as
printed, from link lengths: :func:`planar_2r`, :func:`quadruped_leg` (the branches
solve_all gives for ``planar2r`` and ``quadruped_leg``, NaN alike) and
:func:`spherical_wrist_zyz`; the subproblems they are built of:
:mod:`kinchain.ik.subproblems`. The modules behind these names (``geometry``,
``six_joint``, ``search``, their ``.branches``...) are internal: what ``__all__`` does not
name is not public. :meth:`kinchain.Robot.ik` reaches every registered method by name
(:func:`methods` lists them); it returns an :class:`IKResult` (a tree's IK, a
:class:`TreeIKResult`).

Every module of this package is imported here, so each solver module registers its methods
(:mod:`kinchain.ik.registry` says what a new method touches); the order of the imports does
not matter, each solver's ``rank`` orders the listings.
"""

from __future__ import annotations

import importlib
import pkgutil

from . import subproblems as subproblems
from .analytic import IKBranches as IKBranches
from .analytic import solve_all as solve_all
from .closed_forms import planar_2r as planar_2r
from .closed_forms import quadruped_leg as quadruped_leg
from .closed_forms import spherical_wrist_zyz as spherical_wrist_zyz
from .redundancy import Redundancy as Redundancy
from .registry import methods as methods
from .result import IKResult as IKResult
from .result import TreeIKResult as TreeIKResult
from .srs import arm_angle as arm_angle

for _module in pkgutil.iter_modules(__path__):  # each solver module registers on import
    importlib.import_module(f"{__name__}.{_module.name}")
del _module

__all__ = [
    "IKBranches",
    "IKResult",
    "Redundancy",
    "TreeIKResult",
    "arm_angle",
    "methods",
    "planar_2r",
    "quadruped_leg",
    "solve_all",
    "spherical_wrist_zyz",
    "subproblems",
]
