"""Long runs: millions of FK/Jacobian evaluations, 100k IK solves, memory staying flat.

Skipped by default (tests/conftest.py skips ``slow`` tests when no ``-m`` is given). Run with::

    cd /work/main && PYTHONPATH=src python -m pytest -m slow tests/test_long_run.py -s

(``-s`` shows the throughput and memory lines). A few minutes on two cores.
"""

from __future__ import annotations

import gc
import resource
import time
from pathlib import Path

import numpy as np
import pytest

import kinchain
from conftest import independent_fk, pose_errors, random_q

pytestmark = pytest.mark.slow

MINI = kinchain.load("minibot7r")


def rss_mb() -> float:
    """Resident memory now (Linux /proc), else the peak (getrusage), in MB."""
    statm = Path("/proc/self/statm")
    if statm.exists():
        pages = int(statm.read_text().split()[1])
        return pages * resource.getpagesize() / 2**20
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


@pytest.mark.parametrize("name", ["minibot7r", "panda", "quadruped_leg"])
def test_millions_of_fk_and_jacobians(name):
    robot = kinchain.load(name)
    batch, rounds = 200_000, 10  # 2M FK and 2M Jacobians
    t0 = time.perf_counter()
    for k in range(rounds):
        Q = random_q(robot, batch, seed=100 + k)
        T = robot.fk(Q)
        J = robot.jacobian(Q)
        assert np.isfinite(T).all() and np.isfinite(J).all()
        idx = np.random.default_rng(k).integers(0, batch, 200)
        if robot.dh is not None and robot.dh[0].kind != "fixed":
            np.testing.assert_allclose(T[idx], independent_fk(robot, Q[idx]), atol=1e-12)
        np.testing.assert_array_equal(T[idx[:20]], np.stack([robot.fk(q) for q in Q[idx[:20]]]))
        R = T[..., :3, :3]
        eye = np.broadcast_to(np.eye(3), (batch, 3, 3))
        np.testing.assert_allclose(R @ np.swapaxes(R, -1, -2), eye, atol=1e-12)
    dt = time.perf_counter() - t0
    n = batch * rounds
    print(f"{name}: {n} FK + {n} Jacobians in {dt:.1f} s ({2 * n / dt / 1e6:.2f} M/s)")


def test_frames_in_bulk():
    Q = random_q(MINI, 100_000, seed=5)
    F = MINI.frames(Q)
    assert F.shape == (100_000, 8, 4, 4) and np.isfinite(F).all()
    np.testing.assert_allclose(F[:, -1], MINI.fk(Q), atol=1e-12)


@pytest.mark.parametrize("name", ["minibot7r", "panda", "ur5"])
def test_100k_ik_solves(name):
    robot = kinchain.load(name)
    n, chunk = 100_000, 20_000
    ok_total, t0 = 0, time.perf_counter()
    for k in range(n // chunk):
        targets = robot.fk(random_q(robot, chunk, seed=200 + k))
        res = robot.ik(targets, seed=k)
        assert np.isfinite(res.q).all() and robot.within_limits(res.q).all()
        pe, re = pose_errors(robot.fk(res.q), targets)  # kinchain's FK, every answer
        ok = np.asarray(res.success)
        assert not np.any(ok & ((pe > 1e-6 * (1 + 1e-6)) | (re > 1e-6 * (1 + 1e-6))))
        idx = np.flatnonzero(ok)[:300]  # and the independent FK on a sample
        pe_i, re_i = pose_errors(independent_fk(robot, res.q[idx]), targets[idx])
        assert pe_i.max() <= 1e-6 * (1 + 1e-6) and re_i.max() <= 1e-6 * (1 + 1e-6)
        ok_total += int(ok.sum())
    dt = time.perf_counter() - t0
    print(f"{name}: {n} IK solves in {dt:.1f} s ({n / dt:.0f}/s), success {ok_total / n:.4f}")
    assert ok_total / n >= 0.99


@pytest.mark.parametrize("method", ["auto", "dls", "pinv", "transpose", "decoupled"])
def test_10k_mixed_targets_no_nan_no_lies(method):
    """Reachable, out-of-limits and out-of-reach targets mixed, every method."""
    rng = np.random.default_rng(9)
    n = 10_000 if method != "transpose" else 1_000
    targets = MINI.fk(random_q(MINI, n, seed=9))
    far = rng.random(n) < 0.3
    targets[far, :3, 3] *= rng.uniform(1.5, 4.0, (far.sum(), 1))
    res = MINI.ik(targets, method=method, seed=1, **({"restarts": 3} if method != "auto" else {}))
    assert np.isfinite(res.q).all() and MINI.within_limits(res.q).all()
    pe, re = pose_errors(MINI.fk(res.q), targets)
    ok = np.asarray(res.success)
    assert not np.any(ok & ((pe > 1e-6 * (1 + 1e-6)) | (re > 1e-6 * (1 + 1e-6))))
    assert not np.any(ok & far & (np.linalg.norm(targets[:, :3, 3], axis=1) > 1.2))
    print(f"{method}: {n} mixed targets, success {ok.mean():.3f}")


def test_memory_stays_flat_over_repeated_runs():
    Q = random_q(MINI, 50_000, seed=3)
    targets = MINI.fk(Q[:2_000])

    def work():
        MINI.fk(Q)
        MINI.jacobian(Q)
        MINI.frames(Q[:10_000])
        MINI.ik(targets, seed=0)
        MINI.ik(targets[:200], method="decoupled")
        for q in Q[:2_000]:  # single-configuration paths
            MINI.fk(q)
            MINI.jacobian(q)
        for bad in ([np.nan] * 7, "x", np.zeros(6)):  # error paths too
            with pytest.raises(kinchain.InputError):
                MINI.fk(bad)

    for _ in range(3):  # warm up: compilation, caches, allocator pools
        work()
    gc.collect()
    before, peak_before = rss_mb(), peak_mb()
    t0 = time.perf_counter()
    for _ in range(100):
        work()
    gc.collect()
    after, peak_after = rss_mb(), peak_mb()
    print(
        f"100 rounds in {time.perf_counter() - t0:.1f} s: RSS {before:.1f} -> {after:.1f} MB, "
        f"peak {peak_before:.1f} -> {peak_after:.1f} MB"
    )
    assert after - before < 30.0
    assert peak_after - peak_before < 50.0


def test_transpose_never_hangs_on_200_unreachable_targets_with_50_restarts():
    rng = np.random.default_rng(14)
    d = rng.normal(size=(200, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    targets = np.tile(np.eye(4), (200, 1, 1))
    targets[:, :3, 3] = d * rng.uniform(1.5, 3.0, (200, 1))
    t0 = time.perf_counter()
    res = MINI.ik(targets, method="transpose", restarts=50)
    print(f"transpose: 200 unreachable targets, restarts=50: {time.perf_counter() - t0:.1f} s")
    assert not np.any(res.success) and np.isfinite(res.q).all()


def test_timeout_bounds_the_wall_time():
    rng = np.random.default_rng(15)
    targets = np.tile(np.eye(4), (200, 1, 1))
    targets[:, :3, 3] = rng.uniform(-0.05, 0.05, (200, 3))  # inside the reach, not reachable
    rounds = []  # one attempt of every target, timed in this run: no fixed clock bound
    for _ in range(2):
        t0 = time.perf_counter()
        MINI.ik(targets, method="transpose", restarts=0)
        rounds.append(time.perf_counter() - t0)
    timeout = 0.5
    t0 = time.perf_counter()
    res = MINI.ik(targets, method="transpose", restarts=50, timeout=timeout)
    elapsed = time.perf_counter() - t0
    print(f"transpose with timeout=0.5 s: returned after {elapsed:.1f} s")
    assert not np.any(res.success)
    assert elapsed < 1.5 * timeout + 4 * max(rounds)  # a round may overrun the deadline
