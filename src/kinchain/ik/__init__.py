"""Inverse kinematics: closed forms (every branch) and the registered solvers.

Closed forms of the lecture and the report: :func:`planar_2r`, :func:`quadruped_leg`,
:func:`spherical_wrist_zyz`; every branch of a chain's closed form found by geometry:
:func:`solve_all` (a 7R arm's, given a :class:`Redundancy`: its arm angle, see
:func:`arm_angle`, or a locked joint). :meth:`kinchain.Robot.ik` reaches every registered
method by name (:func:`methods` lists them); it returns an :class:`IKResult`.
"""

from __future__ import annotations

# each solver module registers its methods on import, in this order
from . import numeric as numeric  # "dls", "pinv", "transpose"

from . import decoupled as decoupled  # "decoupled"  # isort: skip
from . import analytic as analytic  # "analytic"  # isort: skip
from . import auto as auto  # "auto", the default  # isort: skip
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
