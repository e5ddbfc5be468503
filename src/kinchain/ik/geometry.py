"""Closed-form IK by geometry: which chains have one, and every branch of it.

A closed form belongs to a geometry detected from the compiled chain, whatever its name,
base, tool or lengths (axes compared at q = 0 with the tolerance ``GEOMETRY_TOL``):

- **planar 2R**: two revolute joints with parallel axes; the end effector moves in a plane
  normal to them (law of cosines, the lecture's 2-link arm): 2 branches;
- **3-joint leg**: a revolute joint (hip abduction), then two revolute joints with parallel
  axes not parallel to the first (hip and knee pitch), with any offsets (the lecture's leg,
  solo12's legs): the hip angle puts the foot in the pitch plane (Paden-Kahan subproblem 4),
  then the planar 2R; 2 hip x 2 knee branches;
- **spherical wrist**: three revolute joints whose axes meet in one point (Paden-Kahan
  subproblems 2 and 1 on the target rotation): 2 branches;
- **6R arms** (:mod:`.six_joint`): a spherical wrist after axes 1, 2 meeting or axes 2, 3
  parallel (Pieper: the Puma), or axes 2-4 parallel with axes 5, 6 meeting (the UR family):
  8 branches; a spherical wrist after general axes 1-3 (subproblem 5), or axes 2-4 parallel
  with axes 5, 6 skew (subproblem 6): up to 8 (a quartic's 4 roots x 2); each of these seen
  from the tool (the chain reversed);
- **6R arms searched, not solved in closed form** (``ClosedForm.search`` says why): within
  ``near_class.NEAR_TOL`` of a class above but not in it, that class's branches polished
  onto the arm (:mod:`.near_class`); with only axes 5, 6 meeting or only axes 2, 3 parallel
  (or, reversed, axes 1, 2 meeting or axes 4, 5 parallel), every branch, up to 16, by the
  1-D search of :mod:`.six_joint_1d` (the many-start search merged in where it finds none or
  an odd number); any other 6R arm: up to 16 branches by the many-start search of
  :mod:`.search`.

Branches are joint values ``q`` (offsets removed), NaN where the target is out of reach.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .. import _backend
from .. import transforms as tf
from ..chain import Chain
from ..errors import InputError, NoSphericalWristError
from . import lines, near_class, search, six_joint, six_joint_1d
from .decoupled import Wrist, find_wrist, wrist_angles  # the decoupled IK's wrist geometry
from .reverse import from_tool, reverse

GEOMETRY_TOL = 1e-9  # |n_a x n_b| of parallel axes; offsets relative to 1 m + the chain's span
PLANAR = "planar 2R (2 revolute joints, parallel axes)"
LEG = "3-joint leg (a revolute hip-abduction joint, then 2 revolute joints with parallel axes)"
WRIST = "spherical wrist (3 revolute joints whose axes meet in one point)"


def geometries() -> tuple[str, ...]:
    """Every geometry with a closed form (or a search), in the order the errors list them:
    the registered 6R classes read from :func:`kinchain.ik.six_joint.names`."""
    return (
        PLANAR, LEG, WRIST, *six_joint.names(), six_joint_1d.TWO_INTERSECTING,
        six_joint_1d.TWO_PARALLEL,
        "any other 6R arm: every branch by a many-start search (kinchain.ik.search)",
    )  # fmt: skip


@dataclass(frozen=True)
class Planar:
    """Two revolute joints a, b with parallel axes, seen in joint a's frame (before its
    rotation): the point is ``Rz(t_a) (c + Rz(s t_b) b)``, ``t = q + offset``, ``s = +-1``
    (the sign of axis b along axis a); it stays at height ``h = c_z + b_z``."""

    l1: float
    l2: float
    phi_c: float
    phi_b: float
    s: float
    h: float
    offsets: tuple[float, float]

    @functools.cached_property
    def _affine(self) -> tuple[np.ndarray, np.ndarray]:
        """(scale, shift) with q = scale (alpha, beta) + shift (see :meth:`solve`)."""
        shift = [
            -self.phi_c - self.offsets[0],
            self.s * (self.phi_c - self.phi_b) - self.offsets[1],
        ]
        return np.array([1.0, self.s]), np.array(shift)

    def solve(self, p: np.ndarray) -> np.ndarray:
        """Both branches ``(N, 2, 2)`` of ``q`` for points ``p`` ``(N, 3)`` in joint a's frame;
        NaN out of reach. The plane is not checked here. With (alpha, beta) the angles of
        ``l1 u(alpha) + l2 u(alpha + beta)`` (:func:`kinchain._backend.planar_2r`):
        ``q_a = alpha - phi_c - offset_a``, ``q_b = s (beta - phi_b + phi_c) - offset_b``."""
        x = np.ascontiguousarray(p[:, 0])
        y = np.ascontiguousarray(p[:, 1])
        ab, _ = _backend.planar_2r(x, y, self.l1, self.l2)
        scale, shift = self._affine
        return ab * scale + shift


def _planar(M: np.ndarray, e: np.ndarray, offsets: tuple[float, float], scale: float) -> Planar:
    """The :class:`Planar` pair of the constant transform M from joint a (after its rotation)
    to joint b (before its rotation) and the point e in joint b's frame (after its rotation)."""
    R, c = M[:3, :3], M[:3, 3]
    s = float(np.sign(R[2, 2]))
    b = R @ e
    l1, l2 = float(np.hypot(c[0], c[1])), float(np.hypot(b[0], b[1]))
    if min(l1, l2) <= GEOMETRY_TOL * scale:
        raise InputError(
            f"the planar pair degenerates: a link length in its plane is {min(l1, l2):.3g} m "
            "(a 2R closed form needs both lengths > 0)"
        )
    return Planar(
        l1, l2, float(np.arctan2(c[1], c[0])), float(np.arctan2(b[1], b[0])), s,
        float(c[2] + b[2]), offsets,
    )  # fmt: skip


@dataclass(frozen=True)
class ClosedForm:
    """A chain's closed form: its geometry's name and ``branches(poses (N, 4, 4)) -> (N, B,
    dof)``; ``positions`` says whether it solves positions (else rotations), ``poses``
    whether it needs full poses (positions and rotations, a 6R arm); ``leg``, for a 3-joint
    leg, its constants as :func:`pack_leg` packs them; ``six_r``, a 6R arm's form for the
    compiled kernel (``branches`` is its ``branches``); ``search``, where the branches come
    from the numerical search of a general 6R (:mod:`.search`) instead, why the arm has no
    closed form ("" for a closed form)."""

    geometry: str
    branches: Callable[[np.ndarray], np.ndarray]
    positions: bool = True
    poses: bool = False
    leg: np.ndarray | None = None  # a 3-joint leg's constants, packed for the C kernels
    six_r: six_joint.SixR | None = None
    search: str = ""


def _axes(chain: Chain) -> tuple[np.ndarray, np.ndarray]:
    """Axis directions (n, 3) and points (n, 3) of the joints at q = 0, in the base frame."""
    T = chain.base.copy()
    dirs, points = [], []
    for j in chain.joints:
        F = T @ j.pre
        dirs.append(F[:3, 2])
        points.append(F[:3, 3])
        T = (
            F @ tf.rot_z(j.offset) @ j.post
            if j.kind == "revolute"
            else F @ tf.trans(z=j.offset) @ j.post
        )
    return np.array(dirs), np.array(points)


@functools.lru_cache(maxsize=256)
def closed_form(chain: Chain) -> ClosedForm:
    """The closed form of the chain's geometry, or an InputError naming the geometries that
    have one and what this chain lacks."""
    n = chain.dof
    kinds = "".join("R" if r else "P" for r in chain.revolute)
    if n not in (2, 3, 6) or "P" in kinds.replace("RRPRRR", "RRRRRR"):
        raise _none(
            chain,
            f"it has {n} joints ({kinds}); closed forms are for 2, 3 or 6 revolute (or RRPRRR)",
        )
    dirs, points = _axes(chain)
    scale = 1.0 + chain.link_length()
    if n == 6:
        return _six_joint(chain, dirs, points, scale, kinds)
    J = chain.joints
    ee = (J[-1].post @ chain.tool)[:3, 3]
    F1inv = tf.inverse(chain.base @ J[0].pre)
    if n == 2:
        if not lines.parallel(dirs[0], dirs[1], GEOMETRY_TOL):
            raise _none(chain, "its 2 axes are not parallel")
        pair = _planar(J[0].post @ J[1].pre, ee, (J[0].offset, J[1].offset), scale)
        return ClosedForm(PLANAR, functools.partial(_planar_branches, F1inv, pair))
    pitch_pair = lines.parallel(dirs[1], dirs[2], GEOMETRY_TOL)  # a leg's hip and knee
    if pitch_pair and not lines.parallel(dirs[0], dirs[1], GEOMETRY_TOL):
        packed = pack_leg(*leg_parts(chain))
        return ClosedForm(LEG, functools.partial(_leg_kernel, packed), leg=packed)
    try:
        wrist = find_wrist(chain, GEOMETRY_TOL)
    except NoSphericalWristError as exc:
        raise _none(chain, f"its axes 2 and 3 are not parallel, and {exc}") from None
    return ClosedForm(WRIST, functools.partial(_wrist_branches, chain, wrist), False)


def _six_joint(
    chain: Chain, dirs: np.ndarray, points: np.ndarray, scale: float, kinds: str
) -> ClosedForm:
    """A 6-joint chain's form: its 6R class; else the class of the chain reversed (seen from
    its tool: a spherical "shoulder" is a spherical wrist there), solved at the inverse
    targets; else a 1-D search class of the chain, then of the chain reversed; else, all
    revolute, the general search; else an InputError."""
    found = six_joint.find(chain, dirs, points, scale, GEOMETRY_TOL)
    if not isinstance(found, str):
        name, form = found
        return ClosedForm(name, form.branches, poses=True, six_r=form)
    back = reverse(chain)
    rdirs, rpoints = _axes(back)
    flipped = six_joint.find(back, rdirs, rpoints, scale, GEOMETRY_TOL)
    if not isinstance(flipped, str):
        name, form = flipped
        solve = functools.partial(from_tool, form.branches)
        return ClosedForm(f"{name}, solved from the tool (the chain reversed)", solve, poses=True)
    why = f"{found}; seen from the tool, {flipped}"
    if kinds == "RRRRRR":  # near a class (the 1-D searches degenerate there): polished
        near = near_class.find(chain, back, (dirs, points), (rdirs, rpoints), scale)
        if near is not None:
            return ClosedForm(near[0], near[1].branches, poses=True, search=why)
    # no closed form: a 1-D search where one joint fixed leaves subproblem 5 or 6
    views = ((chain, dirs, points, ""), (back, rdirs, rpoints, "seen from the tool, "))
    for c, d, p, seen in views:
        line = six_joint_1d.find(c, d, p, scale, GEOMETRY_TOL)
        if isinstance(line, str):
            why += f"; {seen}{line}"
            continue
        name, one = line
        searched: Callable[[np.ndarray], np.ndarray] = one.branches
        if seen:
            searched = functools.partial(from_tool, one.branches)
            name += ", solved from the tool (the chain reversed)"
        safe = functools.partial(search.completed, searched, chain)  # or the general search
        return ClosedForm(name, safe, poses=True, search=why)
    if kinds == "RRRRRR":
        branches = functools.partial(search.branches, chain)
        return ClosedForm(f"{search.GEOMETRY} ({why})", branches, poses=True, search=why)
    raise _none(chain, why)


def _none(chain: Chain, why: str) -> InputError:
    return InputError(
        f"robot {chain.name!r} has no closed-form IK: {why}. Closed forms exist for: "
        + "; ".join(geometries())
        + ". Use method='auto' (or 'decoupled' for an arm with a spherical wrist)"
    )


def _in_frame(Finv: np.ndarray, p: np.ndarray) -> np.ndarray:
    return p @ Finv[:3, :3].T + Finv[:3, 3]


def _planar_branches(F1inv: np.ndarray, pair: Planar, poses: np.ndarray) -> np.ndarray:
    """(N, 2, 2); a target off the arm's plane gets the branches of its projection."""
    return pair.solve(_in_frame(F1inv, poses[:, :3, 3]))


def leg_parts(chain: Chain) -> tuple[np.ndarray, np.ndarray, float, Planar]:
    """The constants of a 3-joint leg (a chain :func:`closed_form` found to be one): ``F1^-1``
    (base -> joint 1 before its rotation), ``M1`` (joint 1 after its rotation -> joint 2
    before its rotation), joint 1's offset and the planar pair of joints 2, 3."""
    J = chain.joints
    ee = (J[-1].post @ chain.tool)[:3, 3]
    scale = 1.0 + chain.link_length()
    pair = _planar(J[1].post @ J[2].pre, ee, (J[1].offset, J[2].offset), scale)
    F1inv = tf.inverse(chain.base @ J[0].pre)
    return F1inv, J[0].post @ J[1].pre, J[0].offset, pair


def pack_leg(F1inv: np.ndarray, M1: np.ndarray, offset1: float, pair: Planar) -> np.ndarray:
    """A 3-joint leg's constants (``LEG_NC``, read-only), in the layout of ``_c/leg.c``:
    ``F1^-1`` (3x4, row-major; base -> joint 1 before its rotation), joint 2's axis ``n``
    and origin ``m`` in joint 1's rotated frame, ``M1``'s rotation (3x3, row-major), ``d =
    h + n . m``, joint 1's offset, then the planar pair l1, l2, phi_c, phi_b, s and its two
    offsets."""
    nrm, m = M1[:3, 2], M1[:3, 3]
    packed = np.concatenate(
        [
            F1inv[:3].ravel(), nrm, m, M1[:3, :3].ravel(),
            [pair.h + nrm @ m, offset1, pair.l1, pair.l2, pair.phi_c, pair.phi_b, pair.s],
            pair.offsets,
        ]
    )  # fmt: skip
    assert packed.size == _backend.LEG_NC
    packed.setflags(write=False)
    return packed


def _leg_kernel(packed: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """(N, 4, 3): hip solutions of subproblem 4 x the knee branches of the planar pair, for
    the foot targets ``poses[:, :3, 3]``, by the C kernel (``_c/leg.c``; its numpy
    transcription, the tests' oracle, is ``tests/reference.py``'s ``leg_branches``)."""
    return _backend.leg_branches(packed, np.ascontiguousarray(poses[:, :3, 3]))


def _wrist_branches(chain: Chain, wrist: Wrist, poses: np.ndarray) -> np.ndarray:
    R_rel = np.swapaxes(chain.base[:3, :3], -1, -2) @ poses[:, :3, :3]
    return wrist_angles(wrist, R_rel) - wrist.offsets
