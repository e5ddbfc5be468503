"""kinchain: kinematics of serial robots (arms and legs) from DH tables.

Public surface::

    robot = kinchain.load("minibot7r")     # or a path to a robot file
    T = robot.fk(q)                         # (..., 4, 4)
    Ts = robot.frames(q)                    # (..., dof + 1, 4, 4)
    J = robot.jacobian(q)                   # (..., 6, dof), rows [v; omega], base frame
    tree = kinchain.load_tree("quadruped")  # several chains from one base: a Tree
    feet = tree.fk(q12, base=T_world_body)  # (..., n_tips, 4, 4)
    viewer = kinchain.view(robot)           # in the browser (the viewer extra): viewer.url

SI units (m, rad) throughout; quaternions are (w, x, y, z).
"""

from __future__ import annotations

from . import _moved
from . import diffkin as diffkin
from . import ik as ik
from . import io as io
from . import rotations as rotations
from . import transforms as transforms
from .chain import DHRow as DHRow
from .errors import InputError as InputError
from .errors import KinchainError as KinchainError
from .errors import NoSphericalWristError as NoSphericalWristError
from .errors import RobotFileError as RobotFileError
from .errors import UnknownRobotError as UnknownRobotError
from .errors import UnreachableError as UnreachableError
from .errors import ViewerUnavailableError as ViewerUnavailableError
from .ik.result import IKResult as IKResult
from .ik.result import TreeIKResult as TreeIKResult
from .io.loading import builtin_names as builtin_names
from .io.loading import builtin_tree_names as builtin_tree_names
from .io.loading import load as load
from .io.loading import load_tree as load_tree
from .robot import Robot as Robot
from .tree import Tree as Tree
from .viewer import view as view

__version__ = "0.1.0"

# The public surface (docs/api.md lists it; a test holds the two equal). The extras'
# modules kinchain.dask, kinchain.plot, kinchain.reach and kinchain.viewer are imported
# by name, so that ``import kinchain`` never loads dask or matplotlib.
__all__ = [
    "DHRow",
    "IKResult",
    "InputError",
    "KinchainError",
    "NoSphericalWristError",
    "Robot",
    "RobotFileError",
    "Tree",
    "TreeIKResult",
    "UnknownRobotError",
    "UnreachableError",
    "ViewerUnavailableError",
    "builtin_names",
    "builtin_tree_names",
    "diffkin",
    "ik",
    "io",
    "load",
    "load_tree",
    "rotations",
    "transforms",
    "view",
]

_moved.install(__name__)
