"""6R arms with only two intersecting axes (5, 6) or two parallel axes (2, 3): every branch by
the 1-D search (kinchain.ik.search_1d, search_1d.c). Random arms of each class on random bases
with random tools: the class detected, FK round trips, branch counts against an independent
many-start numerical search, the kernel against its numpy reference, batch against single,
unreachable and singular targets, the reversed chain (axes 1, 2 meeting; axes 4, 5
parallel)."""

from __future__ import annotations

import numpy as np
import pytest

import kinchain
from conftest import benchmark_module, singular_on_joint3
from kinchain.ik import six_joint_1d, solve_all
from kinchain.ik.geometry import GEOMETRY_TOL, _axes, closed_form
from reference_search_1d import search_1d_branches

BENCH = benchmark_module("search_1d_6r")
SCORE = benchmark_module("branch_count")  # how the benchmark clusters answers
CLASSES = {
    "intersecting": (BENCH.two_intersecting_arm, six_joint_1d.TWO_INTERSECTING),
    "parallel": (BENCH.two_parallel_arm, six_joint_1d.TWO_PARALLEL),
}
CASES = [(name, seed) for name in CLASSES for seed in (1, 2, 3)]


def _search_1d(robot: kinchain.Robot) -> six_joint_1d.Search1D:
    """The arm's 1-D search as detected (the kernel and its numpy reference)."""
    found = six_joint_1d.find(robot.chain, *_axes(robot.chain), 1.0 + robot.chain.link_length(),
                              GEOMETRY_TOL)  # fmt: skip
    assert not isinstance(found, str), found
    return found[1]


def _wrapped(a: np.ndarray) -> np.ndarray:
    return np.abs(np.angle(np.exp(1j * a)))


def _finite(q: np.ndarray) -> np.ndarray:
    return q[np.isfinite(q).all(axis=-1)]


def _fk_error(robot, q: np.ndarray, T: np.ndarray) -> np.ndarray:
    ok = np.isfinite(q).all(axis=-1)
    err = np.abs(robot.fk(np.where(ok[..., None], q, 0.0)) - T[:, None]).max(axis=(-1, -2))
    return np.where(ok, err, 0.0)


@pytest.mark.parametrize(("name", "seed"), CASES)
def test_the_class_is_found_and_every_branch_round_trips(name, seed):
    robot = CLASSES[name][0](seed)
    Q = np.random.default_rng(seed).uniform(-np.pi, np.pi, (100, 6))
    T = robot.fk(Q)
    b = solve_all(robot, T)
    assert b.geometry == CLASSES[name][1]
    assert b.q.shape == (100, 16, 6)
    assert (np.isfinite(b.q).all(axis=-1).sum(axis=-1) == b.count).all()
    assert _fk_error(robot, b.q, T).max() <= 1e-10
    near = np.nanmin(_wrapped(b.q - Q[:, None]).max(axis=-1), axis=-1)
    assert near.max() < 1e-8  # the generating configuration is a branch
    assert b.count.max() >= 6


@pytest.mark.parametrize(("name", "seed"), [(n, s) for n in CLASSES for s in (4, 5, 6)])
def test_every_branch_of_a_many_start_numerical_search_is_found(name, seed):
    """The reference: 1,000 damped least-squares solves per pose from uniform starts, without
    limits (an independent solver: no subproblem, no grid), their exact ends clustered."""
    robot = CLASSES[name][0](seed)
    T = robot.fk(np.random.default_rng(seed + 30).uniform(-np.pi, np.pi, (6, 6)))
    b = solve_all(robot, T)
    for k in range(len(T)):
        found = SCORE.distinct(BENCH.numerical(robot, T[k], 1000, seed=seed), 1e-6)
        ours = _finite(b.q[k])
        assert len(SCORE.distinct(ours, 1e-6)) == b.count[k]  # no branch twice
        for q in found:
            assert _wrapped(ours - q).max(axis=-1).min() < 1e-7, (k, q)
        assert b.count[k] >= len(found)  # any extra branch is exact (the FK test above)


@pytest.mark.parametrize("name", list(CLASSES))
def test_the_kernel_finds_the_branches_of_its_numpy_reference(name):
    robot = CLASSES[name][0](7)
    form = _search_1d(robot)
    T = robot.fk(np.random.default_rng(27).uniform(-np.pi, np.pi, (40, 6)))
    c, ref = form.branches(T), search_1d_branches(form, T)
    assert c.shape == ref.shape == (40, 16, 6)
    for k in range(40):
        a, r = _finite(c[k]), _finite(ref[k])
        assert len(a) == len(r)
        for q in r:
            assert _wrapped(a - q).max(axis=-1).min() < 1e-9


@pytest.mark.parametrize("name", list(CLASSES))
def test_batched_equals_single_and_analytic_ik_reaches(name):
    robot = CLASSES[name][0](8)
    T = robot.fk(np.random.default_rng(18).uniform(-np.pi, np.pi, (6, 6)))
    batch = solve_all(robot, T)
    for k in range(6):
        np.testing.assert_array_equal(solve_all(robot, T[k]).q, batch.q[k])
    res = robot.ik(T, method="analytic")
    assert res.success.all() and np.abs(robot.fk(res.q) - T).max() <= 1e-10


@pytest.mark.parametrize("name", list(CLASSES))
def test_unreachable_targets_give_no_branch(name):
    robot = CLASSES[name][0](9)
    T = robot.fk(np.random.default_rng(19).uniform(-np.pi, np.pi, (4, 6)))
    T[:, :3, 3] += 10.0
    out = solve_all(robot, T)
    assert (out.count == 0).all() and np.isnan(out.q).all()
    assert not robot.ik(T, method="analytic").success.any()


def _singular(robot, q: np.ndarray) -> np.ndarray:
    """q with joint 3 moved (bisection on a sign change of det J) to where the arm loses rank."""

    def det(q3: np.ndarray) -> np.ndarray:
        Qs = np.repeat(q[None], len(q3), axis=0)
        Qs[:, 2] = q3
        return np.linalg.det(robot.jacobian(Qs))

    return singular_on_joint3(q, det)


@pytest.mark.parametrize("name", list(CLASSES))
def test_singular_targets_are_never_flagged_with_an_inexact_branch(name):
    """Targets at singular configurations (det J = 0): every branch returned is exact, and
    the singular configuration is found on 11 of these 12. Along the Jacobian's null
    direction the FK moves only to second order, so a branch exact to 1e-10 lies within about
    1e-5 of it, up to 2e-4 measured: the bound is 1e-3. The miss (parallel, target 4): there
    the singular configuration is a double root of subproblem 6 itself, two branches that
    exist at one value of the free joint only (an isolated tangency no grid sample meets);
    the search reports the other branches, exact."""
    robot = CLASSES[name][0](10)
    Q = np.array([_singular(robot, q) for q in np.random.default_rng(20).uniform(-3, 3, (6, 6))])
    T = robot.fk(Q)
    b = solve_all(robot, T)
    assert (b.count >= 1).all() and _fk_error(robot, b.q, T).max() <= 1e-10
    near = np.nanmin(_wrapped(b.q - Q[:, None]).max(axis=-1), axis=-1)
    assert (near < 1e-3).sum() >= (6 if name == "intersecting" else 5), near


def _reversed_arm(name: str, seed: int) -> kinchain.Robot:
    """An arm of the class seen from its tool: axes 1, 2 meeting, or axes 4, 5 parallel."""
    from kinchain.ik.reverse import reverse

    back = reverse(CLASSES[name][0](seed).chain)
    return kinchain.Robot(f"{name}-reversed", back.joints, back.base, back.tool)


@pytest.mark.parametrize("name", list(CLASSES))
def test_the_reversed_classes_are_solved_from_the_tool(name):
    robot = _reversed_arm(name, 11)
    Q = np.random.default_rng(21).uniform(-np.pi, np.pi, (30, 6))
    T = robot.fk(Q)
    b = solve_all(robot, T)
    assert b.geometry == CLASSES[name][1] + ", solved from the tool (the chain reversed)"
    assert _fk_error(robot, b.q, T).max() <= 1e-10
    assert np.nanmin(_wrapped(b.q - Q[:, None]).max(axis=-1), axis=-1).max() < 1e-8


def test_auto_keeps_the_numerical_solver_on_a_searched_class():
    """The 1-D search is not a closed form (ClosedForm.search says why): method='auto' solves
    these arms numerically, as it does the general 6R."""
    robot = CLASSES["intersecting"][0](12)
    form = closed_form(robot.chain)
    assert form.search and form.six_r is None
    T = robot.fk(np.array([0.3, -0.5, 0.8, 0.1, 0.9, -0.4]))
    res = robot.ik(T, method="auto")
    assert res.success and np.abs(robot.fk(res.q) - T).max() <= 1e-6


def test_the_kernel_and_the_reference_share_their_constants():
    """search_1d.c exports its constants; the numpy reference reads them, and the polish's
    tolerances are the 6R kernel's and the general search's."""
    from kinchain import _backend as B
    from kinchain.ik import search, search_1d

    assert search_1d.GRID == B.SEARCH_1D_GRID and search_1d.SUB == B.SEARCH_1D_SUB
    assert B.SEARCH_1D_EXACT_TOL == B.SIX_R_EXACT_TOL
    assert B.SEARCH_1D_DAMPING == B.SIX_R_POLISH_DAMPING
    assert B.SEARCH_1D_CLUSTER_TOL == search.CLUSTER_TOL
    assert B.SEARCH_1D_BRANCHES == search.MAX_BRANCHES == search_1d.MAX_BRANCHES


# Poses (index into 400 uniform joint vectors, seed 0) whose generating branch the search
# missed: two zeros between two samples on a curve no parabola fits (the middle sample's |e|
# above the vertex test), a near-zero minimum at a sample next to a branch end, and islands
# where the subproblem has solutions between two samples only (arm 4: 0.04 rad wide, arm 6:
# 0.018 rad); none singular (sigma_min / sigma_max 1e-4 to 0.04).
MISSED = [
    ("parallel", 1, 303), ("parallel", 2, 231), ("parallel", 3, 210), ("parallel", 3, 388),
    ("parallel", 4, 138), ("parallel", 6, 222), ("parallel", 6, 280), ("parallel", 7, 238),
    ("parallel", 9, 282), ("parallel", 10, 81), ("intersecting", 5, 347),
]  # fmt: skip


@pytest.mark.parametrize(("name", "seed", "index"), MISSED)
def test_the_generating_branch_is_found_where_zeros_lie_close_or_on_an_island(name, seed, index):
    robot = CLASSES[name][0](seed)
    q = np.random.default_rng(0).uniform(-np.pi, np.pi, (400, 6))[index]
    T = robot.fk(q)[None]
    form = _search_1d(robot)
    for out in (solve_all(robot, T).q, search_1d_branches(form, T)):  # kernel, reference
        assert _fk_error(robot, out, T).max() <= 1e-10
        assert np.nanmin(_wrapped(out[0] - q).max(axis=-1)) < 1e-8


@pytest.mark.parametrize("robot", [CLASSES["parallel"][0](3), kinchain.load("ur5")],
                         ids=["searched", "closed form"])  # fmt: skip
def test_unreachable_is_said_only_where_it_is_proven(robot):
    """A search finding no branch proves nothing within the chain's reach ball: "no branch
    found"; beyond the ball, or where a closed form (a complete formulation) has no real
    root, "unreachable"."""
    from kinchain.ik.numeric import kernel_bounds
    from kinchain.ik.result import NO_BRANCH, UNREACHABLE

    _, reach = kernel_bounds(robot.chain)
    T = np.repeat(np.eye(4)[None], 2, axis=0)
    T[:, :3, 3] = reach[1:4]  # at the first joint: within the ball, no branch reaches it
    T[1, 0, 3] += 2 * reach[4]
    res = robot.ik(T, method="analytic")
    searched = bool(closed_form(robot.chain).search)
    assert res.status.tolist() == [NO_BRANCH if searched else UNREACHABLE, UNREACHABLE]
    assert res.message[0].startswith("no branch found" if searched else "target unreachable")


@pytest.mark.parametrize("name", list(CLASSES))
def test_poses_near_a_singular_configuration_get_branches(name):
    """Poses 1e-4 to 1e-3 rad (random directions) from configurations where det J = 0, 25 on
    each of 4 arms: every one gets a branch (16 and 11 of the 300 got none before), and the
    configuration that generated it is found on most (91 %; 75 and 72 % before; the misses:
    mostly one of two branches within about 1e-4 rad of each other, its twin found)."""
    got, found = [], []
    for seed in (1, 2, 3, 4):
        robot = CLASSES[name][0](seed)
        rng = np.random.default_rng(seed + 100)
        Qs = []
        for q in rng.uniform(-3, 3, (40, 6)):
            try:
                Qs.append(_singular(robot, q))
            except IndexError:  # det J keeps its sign over joint 3
                continue
        Qs = np.array(Qs[:25])
        for dist in (1e-4, 3e-4, 1e-3):
            d = rng.normal(size=Qs.shape)
            Q = Qs + d * (dist / np.linalg.norm(d, axis=1, keepdims=True))
            b = solve_all(robot, robot.fk(Q))
            got.append(b.count)
            found.append(np.nanmin(_wrapped(b.q - Q[:, None]).max(axis=-1), axis=-1) < 1e-6)
    assert (np.concatenate(got) >= 1).all()
    assert np.concatenate(found).mean() >= 0.85  # measured: 0.910 and 0.913
