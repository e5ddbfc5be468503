"""The IK layer: one validated request, the solver registry, the backend seam, closed forms
chosen by geometry, and the truths a user meets (limits beyond pi, positions that never drop
out of success, Ctrl-C, timeouts of any batch size, targets beyond reach)."""

from __future__ import annotations

import _thread
import ast
import re
import signal
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import kinchain
import reference as ref
from kinchain import _backend as B
from kinchain import transforms as tf
from kinchain.cli import main as cli_main
from kinchain.ik import numeric, registry, request
from kinchain.ik.registry import Solver
from kinchain.ik.result import MESSAGES, NO_PROGRESS, NOT_ATTEMPTED, UNREACHABLE

SRC = Path(kinchain.__file__).parent
SAMPLER, SOLVER = 1234, 1  # target sampling seed apart from the solver's restart seed


def sample_q(robot, n, seed=SAMPLER):
    rng = np.random.default_rng(seed)
    lo, hi = np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi)
    return rng.uniform(lo, hi, (n, robot.dof))


def true_errors(robot, q, targets):
    """Position (m) and rotation (rad) errors of q against targets by the numpy reference."""
    T = ref.fk(robot.chain.params, np.asarray(q))
    pe = np.linalg.norm(T[..., :3, 3] - targets[..., :3, 3], axis=-1)
    R = np.swapaxes(T[..., :3, :3], -1, -2) @ targets[..., :3, :3]
    re = np.linalg.norm(kinchain.rotations.rotvec_from_matrix(R), axis=-1)
    return pe, re


# --------------------------------------------------------------------------- structure
def _imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            names.add("." * node.level + (node.module or ""))
            names.update(f"{'.' * node.level}{node.module or ''}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
    return names


def test_only_the_backend_module_calls_the_c_kernels():
    callers = sorted(
        str(p.relative_to(SRC))
        for p in SRC.rglob("*.py")
        if any("_ckernels" in name for name in _imports(p))
    )
    assert callers == ["_backend.py"]


def test_the_solvers_depend_on_the_chain_model_not_on_robot():
    for path in (SRC / "ik").glob("*.py"):
        assert not any(name.endswith("robot") or ".robot." in name for name in _imports(path)), path


def test_the_registry_lists_every_method_and_the_cli_offers_exactly_those(capsys):
    assert registry.methods() == ("auto", "dls", "pinv", "transpose", "decoupled", "analytic")
    assert kinchain.ik.methods() == registry.methods()
    with pytest.raises(SystemExit):
        cli_main(["ik", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "{" + ",".join(registry.methods()) + "}" in out
    for solver in registry.solvers():
        assert " ".join(solver.summary.split()) in out


def test_the_listings_follow_the_solvers_rank_not_the_order_of_registration(monkeypatch):
    listed = registry.solvers()
    for order in (listed[::-1], listed[2:] + listed[:2]):
        monkeypatch.setattr(registry, "_SOLVERS", {s.name: s for s in order})
        assert registry.solvers() == listed
    late = Solver("aaa", "a method registered last", numeric.DLSOptions, numeric.solve, rank=5)
    monkeypatch.setattr(registry, "_SOLVERS", {s.name: s for s in listed + (late,)})
    assert registry.methods() == ("auto", "aaa") + tuple(s.name for s in listed[1:])


def test_every_module_of_kinchain_ik_is_imported_so_a_solver_file_registers_itself():
    names = sorted(p.stem for p in (SRC / "ik").glob("*.py") if p.stem != "__init__")
    assert [n for n in names if f"kinchain.ik.{n}" not in sys.modules] == []
    init = ast.parse((SRC / "ik" / "__init__.py").read_text())
    imported = {a.name for n in ast.walk(init) if isinstance(n, ast.ImportFrom) for a in n.names}
    assert not imported & {"numeric", "decoupled", "analytic", "auto"}  # none named by hand


def test_robot_ik_docstring_lists_every_registered_method_with_its_summary():
    doc = " ".join(kinchain.Robot.ik.__doc__.split())
    assert "{methods}" not in doc
    at = [doc.index(f'``"{s.name}"``: ' + " ".join(s.summary.split())) for s in registry.solvers()]
    assert at == sorted(at)  # in the registry's order


def test_the_docs_method_table_lists_exactly_the_registered_methods_in_order():
    page = (SRC.parents[1] / "docs" / "ik.md").read_text()
    rows = re.findall(r'^\| `"([a-z_]+)"`', page, flags=re.M)
    assert tuple(rows[: len(registry.methods())]) == registry.methods()


def test_a_registered_solver_is_reached_by_robot_ik_with_one_checked_request(monkeypatch):
    seen = []

    def solve(chain, req):
        seen.append(req)
        return numeric.solve(chain, req._replace(options=numeric.DLSOptions()))

    mine = Solver("mine", "a test method", numeric.DLSOptions, solve)
    monkeypatch.setitem(registry._SOLVERS, "mine", mine)
    robot = kinchain.load("minibot7r")
    T = robot.fk(robot.home + 0.1)
    res = robot.ik(T.tolist(), method="mine", tol_position=1e-7)  # a nested list, converted once
    assert res.success
    (req,) = seen
    assert isinstance(req, request.IKRequest) and req.options.tol_position == 1e-7
    for a in (req.poses, req.weights, req.q0):
        assert a.dtype == np.float64 and a.flags.c_contiguous
    assert req.poses.shape == (1, 4, 4) and req.q0.shape == (1, 7) and req.batch == ()
    with pytest.raises(kinchain.InputError, match=r"unknown IK option\(s\) \['step'\] for method"):
        robot.ik(T, method="mine", step=0.5)


def test_the_constants_shared_by_python_and_c_agree():
    assert ref.NJ == B.NJ == kinchain.chain.NJ
    assert ref.CLAMP_REACH == B.CLAMP_REACH
    assert ref.CLOSED_FORM_SLACK == B.CLOSED_FORM_SLACK
    assert len(MESSAGES) == B.IK_N_STATUS and len(set(MESSAGES)) == B.IK_N_STATUS
    codes = [getattr(B, k) for k in dir(B) if k.startswith("IK_") and k[3:] not in
             ("DLS", "PINV", "TRANSPOSE", "N_OPTS", "N_STATUS", "MAX_BUDGET")]  # fmt: skip
    assert sorted(codes) == list(range(B.IK_N_STATUS))
    for solver in registry.solvers():
        opts = solver.options()
        if hasattr(opts, "kernel_opts"):
            assert opts.kernel_opts.shape == (B.IK_N_OPTS,)
    robot = kinchain.load("minibot7r")
    assert np.all(ref.unpack(robot.chain.params)[1][0][2] == (robot.joint_kinds[0] == "prismatic"))


# ------------------------------------------------------------------- the numpy reference
@pytest.mark.parametrize("name", ["minibot7r", "panda", "ur5", "puma560", "quadruped_leg"])
def test_kernels_equal_the_numpy_reference(name):
    robot = kinchain.load(name)
    Q = sample_q(robot, 50)
    P = robot.chain.params
    np.testing.assert_allclose(B.fk(P, Q), ref.fk(P, Q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(B.frames(P, Q), ref.frames(P, Q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(B.jacobian(P, Q), ref.jacobian(P, Q), rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["minibot7r", "panda", "iiwa14"])
def test_one_kernel_ik_step_equals_the_numpy_reference_step(name):
    robot = kinchain.load(name)
    chain = robot.chain
    box, rch = numeric.kernel_bounds(chain)
    w = np.array([rch[0]] * 3 + [1.0] * 3)
    starts = sample_q(robot, 20)
    targets = robot.fk(starts + 0.2)
    opts = numeric.DLSOptions(max_iter=1)
    req = request.IKRequest(targets, np.tile(np.ones(6), (20, 1)), starts, (20,), False, opts)
    q1 = numeric.run(chain, req)[0]
    for k in range(20):
        expect = ref.dls_step(chain.params, starts[k], targets[k], w, robot.lower, robot.upper)
        E0 = 0.5 * np.sum((w * ref.error(chain.params, starts[k], targets[k])) ** 2)
        E1 = 0.5 * np.sum((w * ref.error(chain.params, expect, targets[k])) ** 2)
        if E1 < E0:  # the kernel keeps a step only when it lowers E
            np.testing.assert_allclose(q1[k], expect, rtol=0, atol=1e-10)
        else:
            np.testing.assert_array_equal(q1[k], starts[k])


# ------------------------------------------------------------------ closed forms by geometry
def planar_arm(l1, l2, *, name="my arm", base=None, tool=None, convention="standard", flip=False):
    rows = [
        kinchain.DHRow("j1", "revolute", l1, np.pi if flip else 0.0, 0.0, 0.3, -3.0, 3.0),
        kinchain.DHRow("j2", "revolute", l2, 0.0, 0.1, -0.2, -3.0, 3.0),
    ]
    return kinchain.Robot.from_dh(rows, convention, name=name, base=base, tool=tool)


BASE = tf.trans(0.2, -0.1, 0.5) @ tf.rot_x(0.3) @ tf.rot_z(1.0)
TOOL = tf.trans(0.05, 0.02, 0.03) @ tf.rot_x(0.4) @ tf.rot_z(0.7)


@pytest.mark.parametrize(
    "robot",
    [
        planar_arm(0.7, 0.3),
        planar_arm(0.25, 0.45, base=BASE, tool=TOOL),
        planar_arm(0.4, 0.4, convention="modified", flip=True, tool=TOOL),
    ],
    ids=["plain", "base and tool", "modified, antiparallel axis"],
)
def test_any_planar_2r_gets_the_closed_form_whatever_its_name_base_tool_and_lengths(robot):
    Q = sample_q(robot, 200) * 0.9
    P = robot.fk(Q)[:, :3, 3]
    res = robot.ik(P, method="analytic")
    assert res.success.all()
    pe, _ = true_errors(robot, res.q, robot.fk(Q))
    assert pe.max() <= 1e-12
    assert res.solutions.shape == (200, 2, 2)
    for b in range(2):  # every branch reaches the target
        pb, _ = true_errors(robot, res.solutions[:, b], robot.fk(Q))
        assert pb.max() <= 1e-12
    hit = np.isclose(res.solutions, Q[:, None], atol=1e-9).all(axis=-1).any(axis=1)
    assert hit.all()  # the sampled configuration is one of the branches


def leg(L1, L2, L3, *, name, base=None, tool=None):
    return (
        kinchain.load("quadruped_leg", L1=L1, L2=L2, L3=L3)
        .with_base(np.eye(4) if base is None else base)
        .with_tool(np.eye(4) if tool is None else tool)
        ._replace(name=name)
    )


@pytest.mark.parametrize(
    "robot",
    [
        leg(0.06, 0.25, 0.22, name="another leg"),
        leg(0.0838, 0.2, 0.2, name="moved leg", base=BASE, tool=tf.trans(0.02, 0.0, 0.01)),
        leg(0.0, 0.2, 0.2, name="no hip offset"),
    ],
    ids=["other lengths", "base and foot offset", "L1 = 0"],
)
def test_any_lecture_style_leg_gets_the_closed_form(robot):
    Q = sample_q(robot, 200) * 0.9
    T = robot.fk(Q)
    res = robot.ik(T[:, :3, 3], method="analytic")
    assert res.success.all() and robot.within_limits(res.q).all()
    pe, _ = true_errors(robot, res.q, T)
    assert pe.max() <= 1e-12
    assert res.solutions.shape == (200, 4, 3)


def test_the_geometric_leg_branches_equal_the_lectures_formulas():
    robot = kinchain.load("quadruped_leg")
    Q = sample_q(robot, 100) * 0.8
    p = robot.fk(Q)[:, :3, 3]
    res = robot.ik(p, method="analytic")
    lecture = kinchain.ik.quadruped_leg(p, 0.0838, 0.2, 0.2)  # (N, 2, 3): the printed hip
    wrap = lambda a: np.angle(np.exp(1j * a))  # noqa: E731
    for k in range(100):
        for b in range(2):
            d = np.abs(wrap(res.solutions[k] - lecture[k, b])).max(axis=-1)
            assert d.min() <= 1e-9


def test_a_knee_exactly_at_its_limit_is_reached():
    robot = kinchain.load("quadruped_leg")
    q = np.array([0.1, 0.8, robot.upper[2]])
    res = robot.ik(robot.fk(q)[:3, 3], method="analytic", q0=q)
    assert res.success, res.message
    assert robot.within_limits(res.q) and abs(res.q[2] - robot.upper[2]) <= 1e-12


def test_solo12_legs_from_urdf_get_the_leg_closed_form():
    from test_urdf import erd_robots_dir

    path = erd_robots_dir() / "solo_description/robots/solo12.urdf"
    for foot in ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"):
        robot = kinchain.load(path, base_link="base_link", tip_link=foot)
        Q = sample_q(robot, 100) * 0.9
        T = robot.fk(Q)
        res = robot.ik(T[:, :3, 3], method="analytic")
        assert res.success.all(), foot
        assert true_errors(robot, res.q, T)[0].max() <= 1e-12


def test_a_spherical_wrist_alone_gets_the_closed_form_of_its_rotation():
    mini = kinchain.load("minibot7r")
    wrist = kinchain.Robot.from_dh(mini.dh[4:], name="wrist")
    Q = sample_q(wrist, 100)
    T = wrist.fk(Q)
    res = wrist.ik(T, method="analytic")
    assert res.success.all()
    pe, re = true_errors(wrist, res.q, T)
    assert pe.max() <= 1e-12 and re.max() <= 1e-9


def test_analytic_on_a_chain_without_a_closed_form_names_the_geometries():
    robot = kinchain.load("minibot7r")
    with pytest.raises(kinchain.InputError) as err:
        robot.ik(robot.fk(robot.home), method="analytic")
    msg = str(err.value)
    assert "it has 7 joints" in msg and "planar 2R" in msg and "3-joint leg" in msg
    assert "spherical wrist" in msg
    skew = kinchain.Robot.from_dh(
        [kinchain.DHRow("a", "revolute", 0.3, 0.5, 0.0, 0.0, -3, 3),
         kinchain.DHRow("b", "revolute", 0.3, 0.0, 0.0, 0.0, -3, 3)], name="skew")  # fmt: skip
    with pytest.raises(kinchain.InputError, match="its 2 axes are not parallel"):
        skew.ik([0.3, 0.2, 0.1], method="analytic")


# ------------------------------------------------------------------------------ IK truths
def test_restarts_sample_windows_beyond_pi_inside_the_limits():
    lower = np.array([-0.0175, np.pi + 0.1, -np.inf, 1.0, -10.0])
    upper = np.array([3.75, 3 * np.pi + 0.1, np.inf, np.inf, 10.0])
    rev = np.array([True, True, True, True, True])
    lo, hi = numeric.sampling_box(lower, upper, rev, 1.0)
    assert np.all(lo >= lower) and np.all(hi <= upper) and np.all(lo < hi)
    assert np.all(hi - lo <= 2 * np.pi + 1e-12)
    np.testing.assert_allclose([lo[0], hi[0]], [-0.0175, 3.75])


def test_a_ur5_with_limits_beyond_pi_solves_its_reachable_targets_within_them():
    ur5 = kinchain.load("ur5")
    robot = ur5.with_limits(np.full(6, np.pi + 0.1), np.full(6, 3 * np.pi + 0.1))
    rng = np.random.default_rng(SAMPLER)
    Q = rng.uniform(robot.lower, robot.upper, (200, 6))
    T = robot.fk(Q)
    res = robot.ik(T, seed=SOLVER)
    assert robot.within_limits(res.q).all()
    assert res.success.mean() >= 0.99
    pe, re = true_errors(robot, res.q[res.success], T[res.success])
    assert pe.max() <= 1e-6 and re.max() <= 1e-6


def test_position_never_drops_out_of_success_with_an_unlimited_prismatic_joint(capsys):
    rows = [kinchain.DHRow("lift", "prismatic", 0.0, 0.0, 0.0, 0.0, -np.inf, np.inf),
            kinchain.DHRow("arm", "revolute", 0.3, 0.0, 0.0, 0.0, -3.0, 3.0)]  # fmt: skip
    robot = kinchain.Robot.from_dh(rows, name="lift")
    res = robot.ik([100.0, 0.0, 0.0])  # 100 m away on a cylinder of radius 0.3 m
    assert not res.success
    assert res.position_error >= 99.0
    near = robot.ik([0.0, 0.3, 7.0])  # reachable: the lift travels without limit
    assert near.success and true_errors(robot, near.q, tf.trans(0.0, 0.3, 7.0))[0] <= 1e-6


@pytest.fixture
def ctrl_c(monkeypatch):
    """Python's own SIGINT handler, even where the process started with SIGINT ignored (a
    background job), so that ``_thread.interrupt_main`` raises KeyboardInterrupt."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def deadline_overrun(call, timeout: float, repeats: int = 2) -> float:
    """How far past ``timeout`` ``call(timeout)`` returns, the largest of ``repeats`` runs.
    The kernel looks at its deadline and at its cancel flag at the same points, so this is
    what Ctrl-C may take to stop the same work, measured on this machine now."""
    worst = 0.0
    for _ in range(repeats):
        t = time.monotonic()
        call(timeout)
        worst = max(worst, time.monotonic() - t - timeout)
    return worst


def interrupt_latency(call, after: float) -> float:
    """Seconds from a Ctrl-C ``after`` seconds into ``call()`` to its KeyboardInterrupt."""
    fired: list[float] = []

    def ctrl_c() -> None:
        fired.append(time.monotonic())
        _thread.interrupt_main()

    timer = threading.Timer(after, ctrl_c)
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        call()
    latency = time.monotonic() - fired[0]
    timer.join()
    return latency


def test_ctrl_c_interrupts_a_long_batch_as_promptly_as_its_deadline_and_leaves_no_thread_computing(
    ctrl_c,
):
    """No fixed clock bound: Ctrl-C stops the batch within twice the overrun of a deadline
    on the same work (measured in this run) plus two polls of the waiting thread."""
    robot = kinchain.load("panda")
    T = np.tile(robot.fk(sample_q(robot, 1000)), (200, 1, 1))  # 200,000 targets
    before = {t for t in threading.enumerate() if t.is_alive()}

    def call(timeout: float):  # never converges: minutes of work without a timeout
        return robot.ik(T, tol_position=1e-300, restarts=10, timeout=timeout)

    overrun = deadline_overrun(call, 0.3)
    latency = interrupt_latency(lambda: call(30.0), 0.5)  # 30 s only ends a failing test
    bound = 2 * overrun + 2 * numeric.POLL_S
    assert latency < bound, f"KeyboardInterrupt {latency:.3f} s after Ctrl-C (bound {bound:.3f})"
    assert {t for t in threading.enumerate() if t.is_alive()} == before
    cpu = time.process_time()
    time.sleep(0.3)
    assert time.process_time() - cpu < 0.15  # no kernel thread still computing (one: 0.3 s)


def test_ctrl_c_interrupts_one_target_with_many_restarts(ctrl_c, monkeypatch):
    monkeypatch.setattr(numeric, "PATIENCE", 0)  # else "no progress" ends it within ms
    robot = kinchain.load("panda")
    T = robot.fk(robot.home)
    T[:3, 3] = [0.0, 0.0, 1.35]  # inside the reach ball, beyond the arm within its limits

    def call(timeout: float):
        return robot.ik(T, restarts=10**8, timeout=timeout)

    overrun = deadline_overrun(call, 0.3)
    latency = interrupt_latency(lambda: call(30.0), 0.3)  # 30 s only ends a failing test
    bound = 2 * overrun + 2 * numeric.POLL_S
    assert latency < bound, f"KeyboardInterrupt {latency:.3f} s after Ctrl-C (bound {bound:.3f})"


def test_a_timeout_holds_for_200k_targets_and_names_those_not_attempted():
    """The budget is a quarter of what the whole batch takes in this run; the call returns
    within half of it (no fixed clock bound: the two times are measured side by side)."""
    robot = kinchain.load("minibot7r")
    T = np.tile(robot.fk(sample_q(robot, 1000)), (200, 1, 1))
    t = time.monotonic()
    robot.ik(T, seed=SOLVER)
    whole = time.monotonic() - t
    t = time.monotonic()
    res = robot.ik(T, timeout=whole / 4, seed=SOLVER)
    elapsed = time.monotonic() - t
    assert elapsed < whole / 2, f"took {elapsed:.3f} s of a budget {whole / 4:.3f} s"
    status = np.asarray(res.status)
    untried = status == NOT_ATTEMPTED
    assert untried.any() and res.success.any()
    assert set(res.message[untried]) == {MESSAGES[NOT_ATTEMPTED]}
    assert "not attempted" in MESSAGES[NOT_ATTEMPTED] and "time budget" in MESSAGES[NOT_ATTEMPTED]
    pe, re = true_errors(robot, res.q[res.success], T[res.success])
    assert pe.max() <= 1e-6 and re.max() <= 1e-6  # what it claims is true


def test_a_target_beyond_reach_stops_after_one_attempt_and_says_so():
    robot = kinchain.load("panda")
    T = robot.fk(robot.home)
    T[:3, 3] = [10.0, 0.0, 0.0]
    res = robot.ik(T)
    assert not res.success and res.status == UNREACHABLE
    assert res.iterations <= 30  # one attempt of auto's 30 iterations, not 201 of them


def test_restarts_that_make_no_progress_stop_and_say_so():
    robot = kinchain.load("panda")
    T = robot.fk(robot.home)
    T[:3, 3] = [0.0, 0.0, 1.35]  # inside the reach ball, beyond the arm within its limits
    res = robot.ik(T, restarts=100_000)
    assert not res.success and res.status == NO_PROGRESS
    assert res.iterations < 2000 * 30
    assert "no progress" in res.message


def test_the_lectures_leg_formula_takes_a_zero_hip_offset():
    robot = kinchain.load("quadruped_leg", L1=0.0)
    Q = sample_q(robot, 50) * 0.8
    p = robot.fk(Q)[:, :3, 3]
    branches = kinchain.ik.quadruped_leg(p, 0.0, 0.2, 0.2)
    err = np.linalg.norm(robot.fk(branches)[..., :3, 3] - p[:, None], axis=-1)
    assert err.max() <= 1e-12
    with pytest.raises(kinchain.InputError, match=r"l1 must be a finite length >= 0"):
        kinchain.ik.quadruped_leg(p, -0.1, 0.2, 0.2)


def test_kinchain_ik_all_names_its_public_surface():
    names = kinchain.ik.__all__
    assert names == sorted(names) and len(set(names)) == len(names)
    promised = [
        "solve_all",
        "IKBranches",
        "IKResult",
        "TreeIKResult",
        "Redundancy",
        "methods",
        "arm_angle",
        "planar_2r",
        "quadruped_leg",
        "spherical_wrist_zyz",
        "subproblems",
    ]
    assert sorted(promised) == names
    star: dict = {}
    exec("from kinchain.ik import *", star)
    assert sorted(k for k in star if k != "__builtins__") == names
    assert kinchain.ik.TreeIKResult is kinchain.TreeIKResult
