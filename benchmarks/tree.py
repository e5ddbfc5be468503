"""Rows 8-9: trees. FK of the four feet of solo12 (example-robot-data's URDF, loaded with
``kinchain.load_tree``) against Pinocchio on the same URDF, one configuration and a batch;
and the closed-form IK of the built-in quadruped's four feet, a batch (no peer has one).

Checked first: every foot's FK agrees with Pinocchio to 1e-12, and the closed-form IK of the
quadruped reaches every sampled stance (FK of the answers within 1e-12 m of the targets).
"""

from __future__ import annotations

import importlib.metadata
from collections.abc import Callable
from pathlib import Path

import numpy as np

import kinchain

SOLO12 = "solo_description/robots/solo12.urdf"


def erd_robots() -> Path | None:
    """example-robot-data's robots/ folder, or None when it is not installed."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    for rel in ("cmeel.prefix/share/example-robot-data/robots", "share/example-robot-data/robots"):
        folder = Path(str(dist.locate_file(rel)))
        if folder.is_dir():
            return folder
    return None


def pinocchio_feet(path: Path, tree: kinchain.Tree) -> tuple[Callable, Callable]:
    """Pinocchio's FK of the tree's tips: (one q (dof,) -> (n_tips, 4, 4), a Python loop
    over Q (N, dof) -> (N, n_tips, 4, 4)), joints mapped by name."""
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    idx = np.array([model.joints[model.getJointId(n)].idx_q for n in tree.joint_names])
    frames = [model.getFrameId(t, pin.BODY) for t in tree.tips]
    qp = pin.neutral(model)
    fk_, oMf = pin.framesForwardKinematics, data.oMf

    def one(q: np.ndarray) -> np.ndarray:
        qp[idx] = q
        fk_(model, data, qp)
        return np.array([oMf[f].homogeneous for f in frames])

    def many(Q: np.ndarray) -> np.ndarray:
        return np.array([one(q) for q in Q])

    return one, many


def verify(tree: kinchain.Tree, one: Callable | None, quad: kinchain.Tree, N: int) -> list[str]:
    """The checks, as lines for the report; SystemExit if one fails. ``one``: Pinocchio's
    FK of the feet (None: not installed)."""
    rng = np.random.default_rng(99)
    Q = rng.uniform(tree.lower, tree.upper, (200, tree.dof))
    out = []
    if one is not None:
        err = max(float(np.abs(tree.fk(q) - one(q)).max()) for q in Q)
        if err > 1e-12:
            raise SystemExit(f"solo12 tree FK disagrees with Pinocchio by {err:.3g}")
        out.append(
            f"solo12 tree: FK of the 4 feet agrees with Pinocchio on 200 configurations "
            f"(max |diff| {err:.2g})"
        )
    Qq = rng.uniform(quad.lower, quad.upper, (N, quad.dof))
    feet = quad.fk(Qq)[..., :3, 3]
    res = quad.ik(feet, method="analytic")
    gap = float(np.abs(quad.fk(res.q)[..., :3, 3] - feet).max())
    if res.success_rate != 1.0 or gap > 1e-12:
        raise SystemExit(f"quadruped closed form: success {res.success_rate}, FK gap {gap:.3g}")
    return [
        f"solo12 tree: FK of the 4 feet agrees with Pinocchio on 200 configurations "
        f"(max |diff| {err:.2g})",
        f"quadruped tree: closed-form IK reaches all {N:,} sampled stances (FK within {gap:.2g} m)",
    ]
