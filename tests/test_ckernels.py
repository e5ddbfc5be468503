"""The C kernels: their sin/cos, the SIMD batch path against single calls, the parallel path,
the thread count, and IK results that do not depend on it."""

from __future__ import annotations

import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import kinchain
from conftest import random_q
from kinchain import _ckernels as C
from kinchain.chain import Joint

EYE = np.eye(4)
ONE_JOINT = kinchain.Robot(
    "rz", (Joint("j", "revolute", EYE, EYE, 0.0, -1e308, 1e308, 0.0),), EYE, EYE
)


def special_angles() -> np.ndarray:
    rng = np.random.default_rng(0)
    quarter = np.arange(-64, 65) * (np.pi / 4)
    return np.concatenate(
        [
            [0.0, -0.0, 5e-324, 1e-300, -1e-20, 1e-8, np.pi, -np.pi, 2 * np.pi],
            quarter,
            np.nextafter(quarter, np.inf),
            np.nextafter(quarter, -np.inf),
            rng.uniform(-10, 10, 20_000),
            rng.uniform(-1e6, 1e6, 20_000),
            [1e6, -1e6, np.nextafter(1e6, np.inf), 1e7, -3e9, 1e15, 1e300, -1e308],
        ]
    )


def test_sin_and_cos_are_within_two_ulp_of_one_of_the_c_library():
    x = special_angles()
    T = ONE_JOINT.fk(x[:, None])  # Rz(x): [[c, -s], [s, c]]
    np.testing.assert_allclose(T[:, 0, 0], np.cos(x), rtol=0, atol=2 * np.spacing(1.0))
    np.testing.assert_allclose(T[:, 1, 0], np.sin(x), rtol=0, atol=2 * np.spacing(1.0))
    np.testing.assert_array_equal(T[:, 0, 1], -T[:, 1, 0])
    np.testing.assert_array_equal(T[:, 1, 1], T[:, 0, 0])
    assert np.all(T[:, 0, 0] ** 2 + T[:, 1, 0] ** 2 - 1 <= 4 * np.spacing(1.0))


def test_beyond_a_million_radians_the_c_library_is_used_exactly():
    x = np.array([1e6 * (1 + 2**-40), 1e7, -3e9, 1e300])
    T = ONE_JOINT.fk(x[:, None])
    np.testing.assert_array_equal(T[:, 0, 0], np.cos(x))
    np.testing.assert_array_equal(T[:, 1, 0], np.sin(x))


@pytest.mark.parametrize("n", [1, 7, 8, 9, 255, 256, 257, 1001])
def test_every_batch_size_gives_the_single_call_results_bit_for_bit(n):
    robot = kinchain.load("panda")
    Q = random_q(robot, n, seed=n)
    point = np.array([0.01, -0.02, 0.1])
    batches = (
        robot.fk(Q),
        robot.frames(Q),
        robot.jacobian(Q),
        robot.jacobian(Q, frame="local", link=4, point=point),
    )
    for k in range(n):
        np.testing.assert_array_equal(batches[0][k], robot.fk(Q[k]))
        np.testing.assert_array_equal(batches[1][k], robot.frames(Q[k]))
        np.testing.assert_array_equal(batches[2][k], robot.jacobian(Q[k]))
        single = robot.jacobian(Q[k], frame="local", link=4, point=point)
        np.testing.assert_array_equal(batches[3][k], single)


@pytest.mark.parametrize("where", [0, 300, 4999])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_non_finite_value_in_a_parallel_batch_is_named(where, bad):
    robot = kinchain.load("minibot7r")
    Q = random_q(robot, 5000, seed=1)
    Q[where, 3] = bad
    for f in (robot.fk, robot.frames, robot.jacobian):
        with pytest.raises(
            kinchain.InputError, match=rf"must be finite, got {bad} at index \({where}, 3\)"
        ):
            f(Q)


def test_kernels_return_none_for_input_they_do_not_take():
    p = kinchain.load("planar2r")._params
    for q in ([0.1, 0.2], np.array([1, 2]), np.array([0.1, 0.2], dtype=">f8"), np.zeros(3),
              np.zeros((4, 2))[:, ::-1], np.array([np.nan, 0.0])):  # fmt: skip
        assert C.fk(p, q) is None and C.frames(p, q) is None and C.jacobian(p, q) is None


def test_threads_reports_the_thread_count():
    assert C.threads() >= 1


def test_batched_ik_gives_the_same_answers_on_one_thread_and_on_all():
    robot = kinchain.load("minibot7r")
    T = robot.fk(random_q(robot, 64, seed=5))
    threads = C.threads()
    try:
        C.set_threads(1)
        one = robot.ik(T, seed=3)
    finally:
        C.set_threads(threads)
    every = robot.ik(T, seed=3)
    np.testing.assert_array_equal(one.q, every.q)
    np.testing.assert_array_equal(one.iterations, every.iterations)
    assert one.success.all()
    with pytest.raises(ValueError, match="threads must be >= 1"):
        C.set_threads(0)


FORK_CHILD = """
import multiprocessing as mp
import numpy as np
import kinchain

robot = kinchain.load("minibot7r")
Q = np.random.default_rng(0).uniform(-1, 1, (5000, 7))
reference = robot.fk(Q)  # the parent's helper threads are running now
robot.ik(reference[:32], seed=1)


def child(_):
    return bool(np.array_equal(robot.fk(Q), reference)) and bool(
        robot.ik(reference[:32], seed=1).success.all()
    )


with mp.get_context("fork").Pool(2) as pool:
    print(all(pool.map(child, range(4))))
"""


def test_a_forked_child_computes_batches_in_parallel_without_hanging():
    out = subprocess.run(
        [sys.executable, "-c", FORK_CHILD], capture_output=True, text=True, timeout=60
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "True"


def test_concurrent_python_threads_get_the_same_answers():
    robot = kinchain.load("panda")
    Q = random_q(robot, 6000, seed=9)
    reference = robot.fk(Q)
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda _: robot.fk(Q), range(8)))
    for T in results:
        np.testing.assert_array_equal(T, reference)


def test_the_atan2_of_the_closed_forms_is_within_two_ulp_of_numpy():
    """phi = atan2(r23, r13) and theta = atan2(s, r33) of the ZYZ wrist, against np.arctan2 on
    the same arguments: random rotations, and axis permutations whose entries are +-0 and +-1
    (the signed-zero and x < 0 cases of atan2)."""
    rng = np.random.default_rng(21)
    R = kinchain.rotations.matrix_from_rotvec(rng.normal(size=(20_000, 3)) * 2.0)
    perms = [np.eye(3)[list(p)] * s for p in ([0, 1, 2], [1, 2, 0], [2, 0, 1]) for s in (1, -1)]
    flips = [np.diag(d) for d in ([1, -1, -1], [-1, 1, -1], [-1, -1, 1], [1, 1, 1])]
    R = np.concatenate([R, [f @ p for p in perms for f in flips]])
    R = R[np.linalg.det(R) > 0]
    zyz = kinchain.rotations.euler_zyz_from_matrix(R)
    r13, r23, r33 = R[:, 0, 2], R[:, 1, 2], R[:, 2, 2]
    s = np.sqrt(0.5 * (r13**2 + r23**2 + R[:, 2, 0] ** 2 + R[:, 2, 1] ** 2))
    regular = s >= 1e-13
    for got, want in ((zyz[regular, 0, 0], np.arctan2(r23, r13)[regular]),
                      (zyz[regular, 0, 1], np.arctan2(s, r33)[regular])):  # fmt: skip
        np.testing.assert_array_less(np.abs(got - want), 2.0001 * np.spacing(np.abs(want)) + 1e-300)


BIG = 1 << 21  # items: tens of milliseconds in every kernel below
GIL_CALLS = {  # kernel, and its arguments (built before the call is timed)
    "fk": (C.fk, lambda: (ONE_JOINT._params, np.zeros((BIG, 1)))),
    "rigid_defects": (C.rigid_defects, lambda: (np.tile(EYE, (BIG, 1, 1)), 1e-6)),
    "planar_2r": (C.planar_2r, lambda: (np.ones(BIG), np.ones(BIG), 1.0, 1.0)),
    "quadruped_leg": (C.quadruped_leg, lambda: (np.ones((BIG, 3)), 0.1, 1.0, 1.0, 1.0)),
    "euler_zyz": (C.euler_zyz, lambda: (np.tile(np.eye(3), (BIG, 1, 1)),)),
}


@pytest.mark.parametrize("kernel", list(GIL_CALLS))
def test_large_batches_run_without_the_gil_on_one_thread_too(kernel):
    func, make_args = GIL_CALLS[kernel]
    args = make_args()
    span: list[float] = []

    def work() -> None:
        span.append(time.perf_counter())
        func(*args)  # one call: between calls the interpreter hands the GIL over anyway
        span.append(time.perf_counter())

    threads = C.threads()
    C.set_threads(1)  # the GIL is released with or without helper threads
    try:
        worker = threading.Thread(target=work)
        ticks = []
        worker.start()
        while worker.is_alive():
            ticks.append(time.perf_counter())
            time.sleep(0.0005)
        worker.join()
    finally:
        C.set_threads(threads)
    # with the GIL held, at most a tick or two (a switch before the call) fall between the
    # worker's two stamps; without it, one every half millisecond of the call
    assert sum(span[0] < t < span[1] for t in ticks) >= 3


def test_number_arguments_are_checked_one_at_a_time():
    x = np.zeros(3)
    with pytest.raises(TypeError, match="must be real number, not str"):
        C.planar_2r(x, x, "a", "b")  # the second conversion ran with the first error pending
    with pytest.raises(TypeError, match="must be real number, not list"):
        C.quadruped_leg(np.zeros((3, 3)), 0.1, [], None, 1.0)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: C.planar_2r(np.zeros((2, 2)), np.zeros(4), 1.0, 1.0), r"planar_2r: x must be a "
         r"C-contiguous float64 array of shape \(N,\)$"),
        (lambda: C.planar_2r(np.zeros(2), np.zeros(3), 1.0, 1.0), r"y \(as x\) must be a "
         r"C-contiguous float64 array of shape \(2,\)$"),
        (lambda: C.quadruped_leg(np.zeros((3, 2)), 1, 1, 1, 1), r"p must .* shape \(N, 3\)$"),
        (lambda: C.euler_zyz(np.zeros((2, 9))), r"R must .* shape \(N, 3, 3\)$"),
        (lambda: C.rigid_defects(np.zeros((2, 4, 4), np.float32)), r"T must .* \(N, 4, 4\)$"),
        (lambda: C.jacobian(ONE_JOINT._params, np.zeros(1), 1, np.zeros(4), False),
         r"point must .* shape \(3,\)$"),
        (lambda: C.fk(np.zeros((2, 31)), np.zeros(1)), r"params \(Robot\._params\) must be a "
         r"C-contiguous float64 array of shape \(N,\)$"),
        (lambda: C.set_threads(257), r"threads must be >= 1 and <= 256, got 257"),
    ],
    ids=["x", "y", "p", "R", "T", "point", "params", "threads"],
)  # fmt: skip
def test_kernel_arguments_are_checked_by_one_helper(call, match):
    with pytest.raises((TypeError, ValueError), match=match):
        call()


@pytest.mark.parametrize("n", [1, 7, 5000])  # one, a partial SIMD block, the parallel path
def test_fk_writes_into_a_given_array_and_refuses_a_wrong_one(n):
    robot = kinchain.load("panda")
    Q = random_q(robot, n, 3)
    buf = np.full((2, n, 4, 4), np.nan)
    assert C.fk(robot._params, Q, buf[1]) is not None
    assert np.array_equal(buf[1], C.fk(robot._params, Q)) and np.isnan(buf[0]).all()
    for bad in (np.empty((n, 4, 3)), np.empty((n + 1, 4, 4)), np.empty((n, 8, 4))[:, ::2],
                np.empty((n, 4, 4), dtype=np.float32), np.empty((4, 4))):  # fmt: skip
        with pytest.raises(ValueError, match="out must be a writeable C-contiguous float64"):
            C.fk(robot._params, Q, bad)
    frozen = np.empty((n, 4, 4))
    frozen.setflags(write=False)
    with pytest.raises(ValueError, match="out must be a writeable"):
        C.fk(robot._params, Q, frozen)
