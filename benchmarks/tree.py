"""Rows 8-9: trees. FK of the four feet of solo12 (example-robot-data's URDF, loaded with
``kinchain.load_tree``) against Pinocchio on the same URDF, one configuration and a batch;
``tree.fk`` of one stance against one leg's ``Robot.fk`` of one configuration (the control
loop's call); and the closed-form IK of the four feet of the built-in quadruped and of
solo12, batches on all threads and on one (no peer has one).

Checked first: every foot's FK agrees with Pinocchio to 1e-12, and the closed-form IK of the
quadruped reaches every sampled stance (FK of the answers within 1e-12 m of the targets).
"""

from __future__ import annotations

import importlib.metadata
from collections.abc import Callable
from pathlib import Path

import numpy as np
import timing as tm
from report import Table, log, throughput_cells, versus_rate, versus_time

import kinchain
from kinchain import _backend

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
    return out + [
        f"quadruped tree: closed-form IK reaches all {N:,} sampled stances (FK within {gap:.2g} m)"
    ]


def bench(cfg: dict, present: dict, table: Table, notes: list[str], checks: list[str]) -> None:
    """The tree rows of benchmarks/run.py."""
    folder = erd_robots()
    if folder is None:
        notes.append("note: example-robot-data is not installed; the tree rows are skipped")
        return
    solo = kinchain.load_tree(folder / SOLO12)
    quad = kinchain.load_tree("quadruped")
    N = cfg["batch"]
    one, many = pinocchio_feet(folder / SOLO12, solo) if "pin" in present else (None, None)
    log("trees: verifying solo12 against Pinocchio and the quadruped's closed form")
    checks.extend(verify(solo, one, quad, N))
    rng = np.random.default_rng(7)
    q = np.ascontiguousarray(rng.uniform(solo.lower, solo.upper, solo.dof))
    Q = rng.uniform(solo.lower, solo.upper, (N, solo.dof))
    single = {"kinchain": (solo.fk, q)}
    batch = {"kinchain": (solo.fk, Q)}
    if "pin" in present:
        single["pin"] = (one, q)
        batch["pin"] = (many, Q[: cfg["cap_pin"]])
    log("trees: solo12 FK of the 4 feet")
    st = tm.time_group(
        single, cfg["single_repeats"], cfg["single_target_s"], cfg["single_max_calls"]
    )
    table.add(
        "solo12 tree: FK of 4 feet (4, 4, 4), 1 config, time/call",
        {k: tm.fmt_time_stat(s) for k, s in st.items()},
        versus_time(st),
    )
    st = tm.time_batch(batch, cfg["batch_repeats"])
    cells, rates = throughput_cells(st, {k: len(a) for k, (_, a) in batch.items()}, N)
    table.add(f"solo12 tree: FK of 4 feet, {N:,} configs, throughput", cells, versus_rate(rates))
    for tree in (solo, quad):
        leg_versus_tree(tree, rng, cfg, table, notes)
    log("trees: closed-form IK of the 4 feet")
    for tree in (quad, solo):
        feet = tree.fk(rng.uniform(tree.lower, tree.upper, (N, tree.dof)))[..., :3, 3]
        threads = _backend.threads()
        for n in sorted({threads, 1}, reverse=True):
            _backend.set_threads(n)
            try:
                st = tm.time_batch(
                    {"kinchain": (lambda P, t=tree: t.ik(P, method="analytic"), feet)},
                    cfg["batch_repeats"],
                )
            finally:
                _backend.set_threads(threads)
            table.add(
                f"{tree.name} tree: closed-form IK of 4 feet, {N:,} stances, {n} thread"
                f"{'s' if n > 1 else ''}, throughput",
                {k: tm.fmt_rate_stat(s, N) for k, s in st.items()},
                "no peer has one",
            )


def leg_versus_tree(
    tree: kinchain.Tree, rng: np.random.Generator, cfg: dict, table: Table, notes: list[str]
) -> None:
    """``tree.fk`` of one stance against one leg's ``Robot.fk`` of one configuration (the
    row), and per stance in a batch against the leg's kernel on the 4N leg configurations."""
    leg, cols = tree.robot_and_columns(tree.tips[0])
    q = np.ascontiguousarray(rng.uniform(tree.lower, tree.upper, tree.dof))
    q_leg = np.ascontiguousarray(q[cols])
    st = tm.time_group(
        {"tree": (tree.fk, q), "leg": (leg.fk, q_leg)},
        cfg["single_repeats"],
        cfg["single_target_s"],
        cfg["single_max_calls"],
    )
    ratio = st["tree"].median / st["leg"].median
    table.add(
        f"{tree.name} tree: fk of 4 feet, 1 stance, time/call (one leg's fk: "
        f"{tm.fmt_time_stat(st['leg'])})",
        {"kinchain": tm.fmt_time_stat(st["tree"])},
        f"{ratio:.2f}x one leg's single call",
    )
    N = cfg["batch"]
    Q = rng.uniform(tree.lower, tree.upper, (N, tree.dof))
    legs = np.ascontiguousarray(np.concatenate([Q[:, c] for c in tree.columns]))  # (4N, 3)
    st = tm.time_batch({"tree": (tree.fk, Q), "leg": (leg.fk, legs)}, cfg["batch_repeats"])
    notes.append(
        f"{tree.name} tree fk: one stance takes {ratio:.2f}x one leg's Robot.fk call; a batch "
        f"of {N:,} stances {st['tree'].median / st['leg'].median:.2f}x one leg's kernel on the "
        f"{4 * N:,} leg configurations (the same arithmetic)"
    )
