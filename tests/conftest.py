"""Shared helpers: independent reference computations used across the tests."""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import numpy as np
import pytest

import kinchain


def benchmark_module(name: str):
    """``benchmarks/<name>.py`` as a module (its arms, references and peers' builders), with
    ``benchmarks/`` on the path while it loads (for its own imports)."""
    bench = Path(__file__).resolve().parents[1] / "benchmarks"
    spec = importlib.util.spec_from_file_location(name, bench / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(bench))
    try:
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(bench))
    return module


def singular_on_joint3(q: np.ndarray, det) -> np.ndarray:
    """q with joint 3 moved to where ``det(q3 (k,)) -> (k,)`` changes sign first on a grid
    of 721 values over [-pi, pi], found by 60 bisection steps (a rank loss of the arm)."""
    grid = np.linspace(-np.pi, np.pi, 721)
    d = det(grid)
    i = int(np.flatnonzero(np.sign(d[1:]) != np.sign(d[:-1]))[0])
    lo, hi = grid[i], grid[i + 1]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        same = np.sign(det(np.array([mid]))[0]) == np.sign(det(np.array([lo]))[0])
        lo, hi = (mid, hi) if same else (lo, mid)
    out = q.copy()
    out[2] = 0.5 * (lo + hi)
    return out


def random_q(robot: kinchain.Robot, n: int, seed: int) -> np.ndarray:
    """Joint vectors uniform within the robot's limits, shape (n, dof)."""
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.lower, robot.upper, size=(n, robot.dof))


def so3_log(R: np.ndarray) -> np.ndarray:
    """Rotation vector of a rotation close to identity (test reference, full angle)."""
    angle = np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2
    return w if angle < 1e-12 else w * angle / np.sin(angle)


def numeric_jacobian(fk, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central finite differences of fk: linear rows from positions, angular from the SO(3) log."""
    n = q.shape[0]
    J = np.zeros((6, n))
    for i in range(n):
        dq = np.zeros(n)
        dq[i] = h
        Tp, Tm = fk(q + dq), fk(q - dq)
        J[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        J[3:, i] = so3_log(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * h)
    return J


@pytest.fixture(params=kinchain.builtin_names())
def builtin(request) -> kinchain.Robot:
    return kinchain.load(request.param)


def elementary(axis: str, value: float) -> np.ndarray:
    """4x4 rotation about (``"rx"``, ``"rz"``) or translation along (``"tx"``, ``"tz"``) an axis."""
    T = np.eye(4)
    if axis[0] == "t":
        T["xyz".index(axis[1]), 3] = value
        return T
    c, s = np.cos(value), np.sin(value)
    i, j = (1, 2) if axis == "rx" else (0, 1)
    T[i, i], T[i, j], T[j, i], T[j, j] = c, -s, s, c
    return T


def dh_link(convention: str, a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """A DH link as the product of its four elementary transforms (not kinchain.transforms)."""
    if convention == "standard":  # Rz(theta) Tz(d) Tx(a) Rx(alpha)
        parts = [("rz", theta), ("tz", d), ("tx", a), ("rx", alpha)]
    else:  # Rx(alpha) Tx(a) Rz(theta) Tz(d)
        parts = [("rx", alpha), ("tx", a), ("rz", theta), ("tz", d)]
    T = np.eye(4)
    for axis, value in parts:
        T = T @ elementary(axis, value)
    return T


def rpy_matrix(rpy) -> np.ndarray:
    """URDF roll-pitch-yaw: Rz(yaw) Ry(pitch) Rx(roll), written out (not kinchain.rotations)."""
    r, p, y = rpy
    Rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    Ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    Rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def rodrigues(axis, angle: float) -> np.ndarray:
    """3x3 rotation by ``angle`` about ``axis`` (any length): Rodrigues' formula."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def transform(R=None, p=(0, 0, 0)) -> np.ndarray:
    """4x4 transform of a rotation (default identity) and a translation."""
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = np.eye(3) if R is None else R, p
    return T


def independent_fk(robot: kinchain.Robot, Q: np.ndarray) -> np.ndarray:
    """Plain numpy product of the DH matrices (not kinchain's kernels), for checking answers."""

    def link(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
        return dh_link(robot.convention, a, alpha, d, theta)

    Q = np.atleast_2d(Q)
    out = np.empty((Q.shape[0], 4, 4))
    for n, q in enumerate(Q):
        T = robot.base.copy()
        k = 0
        for row in robot.dh:
            if row.kind == "fixed":
                T = T @ link(row.a, row.alpha, row.d, row.theta)
                continue
            th, d = (
                (row.theta + q[k], row.d) if row.kind == "revolute" else (row.theta, row.d + q[k])
            )
            T = T @ link(row.a, row.alpha, d, th)
            k += 1
        out[n] = T @ robot.tool
    return out


def pose_errors(T: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position error (m) and full rotation angle (rad) between poses (N, 4, 4)."""
    pe = np.linalg.norm(T[..., :3, 3] - target[..., :3, 3], axis=-1)
    R = np.swapaxes(T[..., :3, :3], -1, -2) @ target[..., :3, :3]
    cos = (np.trace(R, axis1=-2, axis2=-1) - 1) / 2
    sin = (
        np.linalg.norm(
            np.stack(
                [
                    R[..., 2, 1] - R[..., 1, 2],
                    R[..., 0, 2] - R[..., 2, 0],
                    R[..., 1, 0] - R[..., 0, 1],
                ],
                axis=-1,
            ),
            axis=-1,
        )
        / 2
    )
    return pe, np.arctan2(sin, cos)


def pytest_collection_modifyitems(config, items):
    """Skip tests marked ``slow`` unless a marker expression is given (``pytest -m slow``)."""
    if config.getoption("markexpr"):
        return
    skip = pytest.mark.skip(reason="slow: run with `python -m pytest -m slow`")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="session")
def dask_client():
    """A dask.distributed client of two single-threaded worker processes on 127.0.0.1
    that import this kinchain (the environment they inherit is set while the cluster
    starts them); closed, with its cluster, at the end of the session."""
    distributed = pytest.importorskip("distributed")
    here = str(Path(kinchain.__file__).parents[1])
    old = {k: os.environ.get(k) for k in ("PYTHONPATH", "KINCHAIN_NUM_THREADS")}
    os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (here, old["PYTHONPATH"]) if p)
    os.environ["KINCHAIN_NUM_THREADS"] = "1"  # one worker process per core
    try:
        cluster = distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        )
    finally:
        for key, value in old.items():
            if value is None:
                del os.environ[key]
            else:
                os.environ[key] = value
    with cluster, distributed.Client(cluster) as c:
        paths = set(c.run(lambda: kinchain.__file__).values())
        assert paths == {kinchain.__file__}, paths
        yield c
