"""A chain seen from its tool: the reversed chain, and branches solved on it.

``T(q)^-1 = tool^-1 post_n^-1 Rz(-(q_n + offset_n)) pre_n^-1 ... base^-1``: the chain from
its tool to its base is a chain of the same joints in reverse order with the joint values
negated, so a closed form of the reversed chain at the inverse targets gives the chain's
branches (a 6R whose first three axes meet is a Pieper arm seen from its tool).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .. import transforms as tf
from ..chain import Chain, Joint


def reverse(chain: Chain) -> Chain:
    """The chain from its tool to its base: ``T_rev(q_rev) = T(q)^-1`` with ``q_rev = -q``
    in reverse order (limits and home likewise)."""
    inv = tf.inverse
    joints = tuple(
        Joint(j.name, j.kind, inv(j.post), inv(j.pre), -j.offset, -j.upper, -j.lower, -j.home)
        for j in reversed(chain.joints)
    )
    return Chain(f"{chain.name}[reversed]", joints, inv(chain.tool), inv(chain.base))


def from_tool(branches: Callable[[np.ndarray], np.ndarray], poses: np.ndarray) -> np.ndarray:
    """The branches of the chain from those of its reverse at the inverse targets."""
    return -branches(np.ascontiguousarray(tf.inverse(poses)))[..., ::-1]
