"""Reachability maps: for each voxel of the space around a robot, the fraction of evenly
spread orientations the end effector can take there, each verified by IK and FK.

The voxels are the cubes of side ``resolution`` on a lattice centred on the first joint's
origin; only those whose centre lies within the reach ball (:func:`kinchain.ik.numeric.reach`,
a ball that holds every position the end effector can take) are solved, the others are
unreachable by construction and left out. The orientations are a super-Fibonacci spiral
(Alexa, "Super-Fibonacci Spirals: Fast, Low-Discrepancy Sampling of SO(3)", CVPR 2022):
``n`` deterministic unit quaternions evenly spread over S^3, so over SO(3). Voxel ``v`` and
orientation ``k`` make target ``T = [R_k, c_v; 0, 1]``; it counts as reached when
``robot.ik(T, seed=seed)`` succeeds and the FK of its answer, evaluated again here, is
within the tolerances. The work goes in chunks of voxels, each one ``robot.ik`` call,
in order or on a Dask cluster, and each finished chunk can be appended to a checkpoint file
at once (:mod:`kinchain.io.checkpoint`), so an interrupted map resumes where it stopped.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from . import _validate
from . import rotations as rot
from .errors import InputError
from .ik import registry
from .ik.numeric import reach
from .io import checkpoint as checkpoints
from .io.files import write_atomically
from .robot import Robot

__all__ = [
    "ReachabilityMap",
    "ik_options",
    "orientations",
    "reachability_map",
    "solve_voxels",
    "voxel_centers",
]

PHI, PSI = math.sqrt(2.0), 1.533751168755204288118041  # Alexa's constants (eq. 8)
RESTARTS = 20  # per target: a map is mostly unreachable poses; 200 found no more (docs/scale.md)
TOL = 1e-6  # m and rad, the IK default
MAX_ORIENTATIONS = 1_000_000  # 72 MB of rotation matrices, about 2.5 degrees apart
MAX_VOXELS = 50_000_000  # of the cube around the reach ball (52% of them in the ball)
K_MAX = (int(MAX_VOXELS ** (1 / 3)) - 1) // 2  # the largest k with (2 k + 1)^3 <= MAX_VOXELS
MAX_TARGETS = 1_000_000  # IK targets of one chunk (voxels x orientations), ~1 GB to solve


def orientations(n: int) -> np.ndarray:
    """``n`` rotation matrices ``(n, 3, 3)`` of the super-Fibonacci spiral (Alexa 2022,
    Algorithm 1): for s = i + 1/2, r = sqrt(s/n), R = sqrt(1 - s/n), alpha = 2 pi s / phi,
    beta = 2 pi s / psi, the quaternion (r sin alpha, r cos alpha, R sin beta, R cos beta)
    taken as (w, x, y, z). At most MAX_ORIENTATIONS, refused before any allocation."""
    n = _validate.integer(n, "orientations", 1)
    if n > MAX_ORIENTATIONS:
        raise InputError(
            f"orientations must be at most {MAX_ORIENTATIONS:,}, got {n:,} (their rotation "
            f"matrices alone would take {n * 72 / 1e9:,.3g} GB)"
        )
    s = np.arange(n) + 0.5
    r, R = np.sqrt(s / n), np.sqrt(1.0 - s / n)
    a, b = 2 * np.pi * s / PHI, 2 * np.pi * s / PSI
    q = np.stack([r * np.sin(a), r * np.cos(a), R * np.sin(b), R * np.cos(b)], axis=-1)
    return rot.matrix_from_quat(q)


def voxel_centers(robot: Robot, resolution: float) -> np.ndarray:
    """Centres ``(V, 3)`` (m, base frame) of the lattice voxels within the reach ball; the
    cube of ``(2 k + 1)^3`` lattice points around it, k = floor(reach / resolution), holds
    at most MAX_VOXELS (checked before any allocation)."""
    res = _validate.real(resolution, "resolution", nonnegative=True)
    center, radius = reach(robot.chain)
    if not (res > 0 and math.isfinite(radius)):
        raise InputError(
            f"need resolution > 0 and a finite reach; got resolution {res:g} m, "
            f"reach {radius:g} m (an unlimited prismatic joint has no finite reach)"
        )
    ratio = radius / res  # a float (inf where res is tiny), compared before any int or array
    if not ratio < K_MAX + 1:
        raise InputError(
            f"resolution {res:g} m is too fine for a reach of {radius:g} m: more than "
            f"{MAX_VOXELS:,} voxels; use a resolution above {radius / (K_MAX + 1):.4g} m"
        )
    k = math.floor(ratio)
    axis = np.arange(-k, k + 1) * res
    grid = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1).reshape(-1, 3)
    return center + grid[np.linalg.norm(grid, axis=1) <= radius]


@dataclass(frozen=True)
class ReachabilityMap:
    """A reachability map: ``reachability`` ``(V,)`` in [0, 1] of voxel centres ``centers``
    ``(V, 3)``; ``manipulability`` ``(V,)``, the best Yoshikawa measure among the reached
    orientations (0 where none); NaN in both where a voxel is not done yet. The arrays of a
    finished map are read-only; ``on_chunk`` sees the map while it is being filled."""

    robot: str
    centers: np.ndarray
    reachability: np.ndarray
    manipulability: np.ndarray
    resolution: float
    orientations: int
    seed: int
    chunk: int

    @property
    def done(self) -> np.ndarray:
        """Boolean ``(V,)``: the voxels solved so far."""
        return ~np.isnan(self.reachability)

    @property
    def complete(self) -> bool:
        return bool(self.done.all())

    def save(self, path: str | Path) -> None:
        """Write an ``.npz`` atomically (a temporary file renamed over ``path``)."""
        with write_atomically(path) as f:
            np.savez(f, **{k: getattr(self, k) for k in (*FIELDS, "centers", *ARRAYS)})

    @classmethod
    def load(cls, path: str | Path) -> ReachabilityMap:
        """A map written by :meth:`save` (``.npz``, complete or not) or the checkpoint file
        of :func:`reachability_map` (its whole chunks; a torn last one is left out)."""
        try:
            if checkpoints.is_checkpoint(path):
                meta, centers, reachability, manipulability = checkpoints.read(path)
                return cls._of(meta, centers, reachability, manipulability)
            with np.load(path) as z:
                return cls._of(z, z["centers"], z["reachability"], z["manipulability"])
        except (OSError, KeyError, ValueError, EOFError) as exc:
            raise InputError(f"{path}: not a kinchain reachability map ({exc})") from None

    @classmethod
    def _of(cls, meta: Any, centers: np.ndarray, r: np.ndarray, w: np.ndarray) -> ReachabilityMap:
        robot, res, m, seed, chunk = (meta[k] for k in FIELDS)
        return cls(str(robot), centers, r, w, float(res), int(m), int(seed), int(chunk))


FIELDS = ("robot", "resolution", "orientations", "seed", "chunk")  # the scalars of a map
ARRAYS = ("reachability", "manipulability")


def solve_voxels(
    robot: Robot, centers: np.ndarray, rotations: np.ndarray, seed: int, options: dict[str, Any]
) -> tuple[np.ndarray, np.ndarray]:
    """(reachability, best manipulability) ``(v,)`` of ``centers`` ``(v, 3)``: one
    ``robot.ik`` call on the ``v * m`` targets, each answer checked again by FK."""
    v, m = len(centers), len(rotations)
    T = np.zeros((v, m, 4, 4))
    T[..., :3, :3] = rotations
    T[..., :3, 3] = centers[:, None, :]
    T[..., 3, 3] = 1.0
    res = robot.ik(T.reshape(-1, 4, 4), **ik_options(seed, options))
    F = robot.fk(res.q).reshape(v, m, 4, 4)
    pos = np.linalg.norm(F[..., :3, 3] - T[..., :3, 3], axis=-1)
    cos = (np.einsum("...ij,...ij->...", F[..., :3, :3], T[..., :3, :3]) - 1.0) / 2.0
    angle = np.arccos(np.clip(cos, -1.0, 1.0))
    slack = 1.0 + 1e-6  # FK in numpy may differ from the kernel's in the last bits
    tp, tr = options.get("tol_position", TOL) * slack, options.get("tol_rotation", TOL) * slack
    ok = np.asarray(res.success).reshape(v, m) & (pos <= tp + 1e-12) & (angle <= tr + 1e-9)
    w = np.where(ok, robot.manipulability(res.q).reshape(v, m), 0.0)
    return ok.mean(axis=1), w.max(axis=1)


def ik_options(seed: int, options: dict[str, Any]) -> dict[str, Any]:
    """``options`` for ``robot.ik`` with ``seed`` and ``restarts`` (default RESTARTS) added
    where the method takes them."""
    takes = {name for name, _, _ in registry.get(options.get("method", "auto")).options.describe()}
    extra = {"seed": seed, "restarts": RESTARTS}
    return {**{k: v for k, v in extra.items() if k in takes}, **options}


def reachability_map(
    robot: Robot,
    resolution: float = 0.05,
    orientations_per_voxel: int = 64,
    *,
    seed: int = 0,
    chunk: int = 256,
    options: dict[str, Any] | None = None,
    resume: ReachabilityMap | None = None,
    checkpoint: str | os.PathLike[str] | None = None,
    client: Any = None,
    on_chunk: Callable[[ReachabilityMap, int], None] | None = None,
) -> ReachabilityMap:
    """The reachability map of ``robot`` (see the module docstring), ``chunk`` voxels per
    ``robot.ik`` call with ``options`` (``restarts`` default 20, tolerances, ``method``);
    ``chunk`` x ``orientations_per_voxel`` is at most MAX_TARGETS.

    ``resume``: a partial map of the same robot and parameters (:meth:`ReachabilityMap.load`);
    its done voxels are kept. ``checkpoint``: a file written at the start with the map so far
    and then appended to after every chunk with that chunk alone, so an interrupted or
    crashed run loses no finished chunk; resume from it with
    ``resume=ReachabilityMap.load(checkpoint)`` (the same path may be given again).
    ``client``: a ``dask.distributed.Client``; the chunks run on its workers (the robot
    scattered to each once), else here, in order. ``on_chunk(map, voxels_just_done)`` is
    called after every chunk (after its checkpoint record) with the map so far and the count
    of its voxels that were not done before, e.g. to show progress; a KeyboardInterrupt
    between chunks leaves the map of the chunks done with it.
    """
    _check_types(robot, resume, checkpoint, client, on_chunk)
    seed = _validate.integer(seed, "seed", 0)
    chunk = _validate.integer(chunk, "chunk", 1)
    opts = dict(options or {})
    robot.ik(robot.fk(robot.home), **ik_options(seed, opts))  # a bad option fails here, at once
    rotations = orientations(orientations_per_voxel)
    if chunk * len(rotations) > MAX_TARGETS:
        raise InputError(
            f"chunk {chunk:,} x {len(rotations):,} orientations make {chunk * len(rotations):,}"
            f" IK targets a call; at most {MAX_TARGETS:,}: use a smaller chunk"
        )
    centers = voxel_centers(robot, resolution)
    nan = np.full(len(centers), np.nan)
    state = ReachabilityMap(
        robot.name, centers, nan, nan.copy(), float(resolution), len(rotations), seed, chunk
    )
    if resume is not None:  # its arrays copied: the caller's map is not changed
        _check_resume(state, resume)
        state = dataclasses.replace(
            resume,
            centers=resume.centers.copy(),
            reachability=resume.reachability.copy(),
            manipulability=resume.manipulability.copy(),
        )
    todo = _todo(state.done, chunk)
    store = None if checkpoint is None else _start_checkpoint(checkpoint, state)
    try:
        for start, (r, w) in _run(robot, centers, rotations, seed, opts, chunk, todo, client):
            part = slice(start, start + len(r))
            new = int(np.isnan(state.reachability[part]).sum())  # a resumed chunk may be part-done
            state.reachability[part], state.manipulability[part] = r, w
            if store is not None:
                store.append(start, r, w)
            if on_chunk is not None:
                on_chunk(state, new)
    finally:
        if store is not None:
            store.close()
    for a in (state.centers, state.reachability, state.manipulability):
        a.setflags(write=False)
    return state


def _check_types(robot: Any, resume: Any, checkpoint: Any, client: Any, on_chunk: Any) -> None:
    if not isinstance(robot, Robot):
        raise InputError(f"robot must be a kinchain Robot, got {type(robot).__name__}")
    if resume is not None and not isinstance(resume, ReachabilityMap):
        raise InputError(
            f"resume must be None or a ReachabilityMap (ReachabilityMap.load(path) reads "
            f"one), got {type(resume).__name__}"
        )
    if checkpoint is not None and not isinstance(checkpoint, (str, os.PathLike)):
        raise InputError(f"checkpoint must be None or a path, got {type(checkpoint).__name__}")
    if client is not None and not callable(getattr(client, "submit", None)):
        raise InputError(
            f"client must be None or a dask.distributed.Client, got {type(client).__name__}"
        )
    if on_chunk is not None and not callable(on_chunk):
        raise InputError(f"on_chunk must be None or callable, got {type(on_chunk).__name__}")


def _todo(done: np.ndarray, chunk: int) -> list[int]:
    """The starts of the chunks with a voxel not done: one pass over ``done``."""
    pad = np.ones(-len(done) % chunk, bool)
    whole = np.concatenate([done, pad]).reshape(-1, chunk).all(axis=1)
    return [int(i) * chunk for i in np.flatnonzero(~whole)]


def _start_checkpoint(
    path: str | os.PathLike[str], state: ReachabilityMap
) -> checkpoints.Checkpoint:
    """The checkpoint file at ``path`` written with ``state``, open for its chunks."""
    meta = {k: getattr(state, k) for k in FIELDS}
    try:
        return checkpoints.create(
            path, meta, state.centers, state.reachability, state.manipulability
        )
    except OSError as exc:
        raise InputError(f"checkpoint {path}: cannot write it ({exc.strerror})") from None


def _check_resume(new: ReachabilityMap, old: ReachabilityMap) -> None:
    diff = [
        f"{k} {getattr(old, k)!r} (now {getattr(new, k)!r})"
        for k in FIELDS
        if getattr(old, k) != getattr(new, k)
    ]
    if not diff and not np.array_equal(old.centers, new.centers):
        diff = ["the voxel centres (the robot's geometry changed)"]
    if diff:
        raise InputError(f"cannot resume: the saved map has {', '.join(diff)}")


def _run(
    robot: Robot,
    centers: np.ndarray,
    rotations: np.ndarray,
    seed: int,
    options: dict[str, Any],
    chunk: int,
    starts: list[int],
    client: Any,
) -> Iterator[tuple[int, tuple[np.ndarray, np.ndarray]]]:
    """(start, result) of each chunk, in order here or as they finish on the cluster."""
    if client is None:
        for s in starts:
            yield s, solve_voxels(robot, centers[s : s + chunk], rotations, seed, options)
        return
    from distributed import as_completed

    shipped = client.scatter(robot, broadcast=True, hash=False)
    futures = {
        client.submit(
            solve_voxels, shipped, centers[s : s + chunk], rotations, seed, options, pure=False
        ): s
        for s in starts
    }
    try:
        for fut in as_completed(futures):
            yield futures[fut], fut.result()
    finally:  # an interrupt or error: what was not done is not left running
        client.cancel(list(futures))
