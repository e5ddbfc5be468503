"""The compiled kernels' results, named: one :class:`~typing.NamedTuple` per kernel output.

The kernels (``kinchain._ckernels``, documented in :mod:`kinchain._backend`) return plain
tuples; the solvers name them once, here, and read fields by name, never by position (on
the hottest paths, one call's fields are unpacked into names instead: ``six_r_solve``'s
(branches, hits, inside, count, errors, q, status, position and rotation errors), in
:mod:`kinchain.ik.analytic`).
Arrays are as the kernel returns them (``N`` targets, ``B`` branches, ``n`` joints); SI
units (m, rad).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Answer(NamedTuple):
    """The chosen configuration of every target: ``q`` ``(N, n)``, ``status`` ``(N,)``
    int64 (the ``IK_*`` codes of :mod:`kinchain.ik.result`), its position (m) and rotation
    (rad) errors ``(N,)``."""

    q: np.ndarray
    status: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray


class Checked(NamedTuple):
    """``_backend.check_branches`` (``_c/branches.c``): a closed form's branches checked by
    FK against the targets. ``branches`` ``(N, B, n)`` fitted into the limits nearest q0,
    ``hits`` ``(N, B)`` (reach the target within the tolerances), ``inside`` ``(N, B)``
    (within the limits), then the chosen answer (:class:`Answer`'s fields)."""

    branches: np.ndarray
    hits: np.ndarray
    inside: np.ndarray
    q: np.ndarray
    status: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray


class Attempts(NamedTuple):
    """``_backend.ik_solve`` (``_c/ik.c``), the numerical solver's attempts on every target:
    the best ``q`` ``(N, n)``, ``status`` ``(N,)`` int64, ``iterations`` ``(N,)`` int64
    (summed over the attempts), its position (m) and rotation (rad) errors ``(N,)`` and
    ``residual`` ``(N,)``, ``E = r.r / 2`` of the weighted residual ``r`` it minimised."""

    q: np.ndarray
    status: np.ndarray
    iterations: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    residual: np.ndarray
