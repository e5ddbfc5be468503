"""6R arms near a closed-form class: that class's branches polished onto the arm, and a search.

An arm whose axes miss a 6R class of :mod:`.six_joint` by more than ``GEOMETRY_TOL`` but by
no more than ``NEAR_TOL`` (a wrist offset of a micrometre, an axis tilted by 1e-8 rad: the
rounding of a URDF) has no closed form, and the 1-D searches degenerate there (the
subproblem they sample loses a dimension: they find nothing, slowly). The class's formulas
applied to the arm's own axes (the class detected at the arm's ``margin``, the least power
of ten from ``GEOMETRY_TOL`` up that finds it) give branches off by about the deviation;
up to ``NEAR_STEPS`` damped Newton steps on the arm's FK from each, from within
``search_1d.NEWTON_NEAR`` (:func:`kinchain.ik.six_joint.exact`), reach its exact branches
near them. The arm may have more branches than the class (a 6R has up to 16): beyond
``SEED_TOL`` the many-start search of :mod:`.search` runs too, and the two are merged;
within it the search runs only where the polished branches are none or odd in number
(:func:`kinchain.ik.search.completed`). Measured against a 1,024-start search on a Puma
560 with a wrist offset and a UR5 with axis 3 tilted (30 poses each): the polished branches
alone found all of them up to a margin of 1e-3, and 227 of 230 to 79 of 226 at 1e-2, where
the search found the rest but 2. Complete in practice, not by proof.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable

import numpy as np

from ..chain import Chain
from . import search, search_1d, six_joint
from .reverse import from_tool

NEAR_TOL = 1e-2  # |n_a x n_b| of axes near parallel; offsets relative to 1 m + the span
SEED_TOL = 1e-4  # within this margin the polished branches suffice (where even in number)
NEAR_STEPS = 12  # Newton steps from a branch of the class near the arm
MARGINS = tuple(10.0**k for k in range(-8, -1))  # tried in turn, up to NEAR_TOL


@dataclasses.dataclass(frozen=True)
class Near:
    """A 6R arm near a class: ``seeds(poses (N, 4, 4)) -> (N, 8, 6)``, the raw branches of
    the class's formulas on the arm's axes (NaN where none); ``margin``, the tolerance at
    which the class was found."""

    chain: Chain
    scale: float
    seeds: Callable[[np.ndarray], np.ndarray]
    margin: float

    def polished(self, poses: np.ndarray) -> np.ndarray:
        """The seeds of poses ``(N, 4, 4)`` polished onto the arm, the distinct exact
        branches they reach ``(N, MAX_BRANCHES, 6)``, NaN-padded."""
        with np.errstate(invalid="ignore"):
            raw = self.seeds(poses)
            near = search_1d.NEWTON_NEAR
            return search.merged(
                six_joint.exact(self.chain, self.scale, poses, raw, near, NEAR_STEPS)
            )

    def branches(self, poses: np.ndarray) -> np.ndarray:
        """Every exact branch found ``(N, 16, 6)`` of poses ``(N, 4, 4)``, NaN-padded: the
        seeds polished, with the many-start search's merged in (beyond ``SEED_TOL``, or
        where the polished ones are none or odd in number)."""
        if self.margin <= SEED_TOL:
            return search.completed(self.polished, self.chain, poses)
        return search.merged(self.polished(poses), search.branches(self.chain, poses))


def find(
    chain: Chain, back: Chain, axes: tuple[np.ndarray, np.ndarray],
    back_axes: tuple[np.ndarray, np.ndarray], scale: float,
) -> tuple[str, Near] | None:  # fmt: skip
    """(geometry, search) of a 6R chain near a class of :mod:`.six_joint`, or, seen from
    its tool, near one (``back`` the chain reversed; ``axes`` and ``back_axes`` their
    directions and points at q = 0); None if neither is."""
    for margin in MARGINS:
        found = six_joint.find(chain, *axes, scale, margin)
        if not isinstance(found, str):
            name, form = found
            seeds = form.form.branches
            break
        flipped = six_joint.find(back, *back_axes, scale, margin)
        if not isinstance(flipped, str):
            name, form = flipped
            name += ", seen from the tool (the chain reversed)"
            seeds = functools.partial(from_tool, form.form.branches)
            break
    else:
        return None
    how = "" if margin <= SEED_TOL else f", with a {search.STARTS}-start search"
    geometry = (
        f"6R near the class '{name}' (its axes within {margin:g} of it): that class's "
        f"branches polished onto the arm{how} (not a closed form)"
    )
    return geometry, Near(chain, scale, seeds, margin)
