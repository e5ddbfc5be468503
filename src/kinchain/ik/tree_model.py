"""What the tree IK reads of a :class:`kinchain.Tree`: the model's side of the contract.

The solvers of :mod:`kinchain.ik.tree` take any object with these members (the ``Tree``
has them); they never import the model, which calls them from ``Tree.ik``.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from ..chain import Chain, JointModel


class HasChain(Protocol):
    """A serial robot as the tree IK sees it: its compiled chain."""

    @property
    def chain(self) -> Chain: ...


class TreeModel(JointModel, Protocol):
    """A tree of serial chains from one base (:class:`kinchain.Tree`): ``robots[k]`` reaches
    ``tips[k]`` with the joints ``columns[k]`` of ``q``; ``_params`` is the tree packed for
    the kernels and ``_gathers[k]`` the columns as a slice where they are consecutive."""

    @property
    def tips(self) -> tuple[str, ...]: ...
    @property
    def robots(self) -> tuple[HasChain, ...]: ...
    @property
    def columns(self) -> tuple[np.ndarray, ...]: ...
    @property
    def _params(self) -> np.ndarray: ...
    @property
    def _gathers(self) -> tuple[slice | np.ndarray, ...]: ...

    def __hash__(self) -> int: ...  # the solvers cache per tree
    def fk(self, q: np.ndarray) -> np.ndarray: ...
    def jacobian(self, q: np.ndarray) -> np.ndarray: ...
