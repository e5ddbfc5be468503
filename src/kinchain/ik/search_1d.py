"""Every zero of a family of scalar errors over one joint angle: the 1-D search of IK-Geo
(Elias & Wen, 2022) for 6R arms with only two intersecting or two parallel axes.

Fixing one joint angle ``t`` leaves a problem solved by subproblem 5 or 6
(:mod:`.six_joint_1d`): up to ``SLOTS`` partial solutions ``P_s(t)`` (the joint angles it
fixes), each with a scalar error ``e_s(t)`` that vanishes where the partial solution extends to
an answer of the whole pose. Every answer is a zero of one of them. ``search_1d.c`` runs
these steps per target (its numpy transcription, batched over targets x samples, is the
tests' oracle: ``tests/reference_search_1d.py``); this module holds the constants it shares
with the kernel and the protocol of a problem (:mod:`.six_joint_1d`'s classes):

1. **grid**: ``e`` and ``P`` at ``GRID`` samples of ``t`` over ``[-pi, pi]`` and one beyond
   (the interval past pi repeats the first; its zeros are merged). The slots of a subproblem
   hold sorted roots of a quartic, not continuous branches: slot ``s`` at sample ``g``
   continues as the slot ``r`` at ``g + 1`` whose ``P_r`` lies nearest ``P_s`` (the largest
   wrapped joint difference), if within ``MATCH_TOL`` and less than half the second nearest.
2. **brackets**: a sign change of ``e`` along a branch between two samples, refined by
   ``REFINE_STEPS`` steps of regula falsi (Illinois' variant), each new sample's branch the
   slot nearest the bracket's interpolated ``P``.
3. **near-zero minima**: a local minimum of ``|e|`` along a branch without a sign change (a
   tangent zero, or two zeros between two samples, which a sign test misses) whose parabola
   through the three samples reaches 0, or comes within ``PROBE_RATIO |e|`` of it, or whose
   ``|e|`` is within ``PROBE_SWING`` times its larger change to a neighbour (near a
   singular target two zeros lie close, on a curve no parabola fits): up to
   ``PROBE_STEPS`` steps of successive parabolic interpolation on ``e``; a vertex of the other
   sign gives two brackets (step 2), else the least ``|e|`` found is a tangency seed.
4. **branch ends**: an interval where a slot has no continuation (two roots of the quartic
   meet: a branch ends, or one moves too fast to follow) is cut in ``SUB``, ``SPLITS`` times,
   each cut with one step of the cut beyond each end and the samples before and after it
   (steps 1-5 again; a minimum at an end has a near and a far neighbour, and sign changes
   count out there too); at the last cut, where two branches that end (or begin) together
   have both signs of ``e`` (a zero on the way from one to the other), their samples are
   seeds.
5. **islands**: where the quartic has a complex pair near the real axis (``near``, the
   least ``|Im x| / (1 + |x|)`` of its other roots, :func:`kinchain.ik.subproblems.sp6_near`),
   two new branches may exist between two samples only; a local minimum of ``near^2`` that
   could reach 0 there is followed, and a sample with other slots found
   between them is scanned one level deeper, as in step 4.
6. every candidate's remaining joints (``complete``), then up to ``NEWTON_STEPS`` Newton steps
   on the full pose (:func:`kinchain.ik.six_joint.exact`, from within ``NEWTON_NEAR``); kept
   only if its FK lies within the 6R kernel's ``EXACT_TOL``; answers within ``CLUSTER_TOL``
   rad of each other on every joint merged.

Complete in practice, not by proof: a zero is missed where two lie closer together than the
samples and the probes resolve, or on a branch that exists at one value of ``t`` only (a
double root of the subproblem: a singular target); the tests measure the count against a
many-start numerical search. Branches ``(N, MAX_BRANCHES, 6)``, NaN-padded.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from .. import _backend
from . import search

GRID = _backend.SEARCH_1D_GRID  # samples of the free joint over [-pi, pi)
SPLITS = (
    _backend.SEARCH_1D_SPLITS
)  # times an interval where a branch ends (or two meet): subdivided
SUB = _backend.SEARCH_1D_SUB  # into this many
SLOTS = 4  # partial solutions per sample (subproblems 5 and 6: up to 4)
MATCH_TOL = _backend.SEARCH_1D_MATCH_TOL  # rad: a slot continues as the next sample's nearest slot
REFINE_STEPS = _backend.SEARCH_1D_REFINE_STEPS  # regula falsi steps per bracket
PROBE_RATIO = _backend.SEARCH_1D_PROBE_RATIO  # a minimum's parabola within this x |e| of 0: probed
PROBE_STEPS = _backend.SEARCH_1D_PROBE_STEPS  # parabolic steps per probed minimum
NEWTON_NEAR = _backend.SEARCH_1D_NEWTON_NEAR  # candidates this close (m / scale, rad): Newton steps
NEWTON_STEPS = _backend.SEARCH_1D_NEWTON_STEPS
CLUSTER_TOL = search.CLUSTER_TOL
MAX_BRANCHES = search.MAX_BRANCHES

PROBE_SWING = _backend.SEARCH_1D_PROBE_SWING  # or a minimum's |e| within this x its larger change
ISLAND_RATIO = (
    _backend.SEARCH_1D_ISLAND_RATIO
)  # a minimum of near^2 within this x its change: followed
ISLAND_STEPS = _backend.SEARCH_1D_ISLAND_STEPS  # samples per followed minimum of near^2
ISLAND_REACH = _backend.SEARCH_1D_ISLAND_REACH  # each this many times as far as an arm meets 0

Data = dict[str, np.ndarray]
Errors = tuple[np.ndarray, np.ndarray, np.ndarray]  # e (..., S), P (..., S, k), near (...)


class Problem(Protocol):
    """A 6R arm's 1-D family: ``targets(poses (N, 4, 4))`` the per-target data (arrays with
    leading axis N); ``errors(data, t)``: ``(e (..., SLOTS), P (..., SLOTS, k))`` at the free
    angles ``t`` ``(...)`` (data broadcast against them), NaN where a slot is empty;
    ``complete(data, t, P)``: the joints ``(..., 6)`` of the partial solutions ``P``
    ``(..., k)`` at ``t``."""

    def targets(self, poses: np.ndarray) -> Data: ...

    def errors(self, data: Data, t: np.ndarray) -> Errors: ...

    def complete(self, data: Data, t: np.ndarray, P: np.ndarray) -> np.ndarray: ...
