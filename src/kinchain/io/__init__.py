"""Reading robot models: built-in names, robot files (TOML), tree files and URDF.

:func:`load` returns a :class:`kinchain.Robot`, :func:`load_tree` a :class:`kinchain.Tree`;
docs/robot-files.md describes the file formats.
"""

from .loading import builtin_names, builtin_tree_names, load, load_tree

__all__ = ["builtin_names", "builtin_tree_names", "load", "load_tree"]
