"""The IK rows of the benchmark table: success, mean, median and lies of every solver, and
one ``robot.ik(T)`` per target against its own solve."""

from __future__ import annotations

import time

import ik_protocol as ikp
import numpy as np
import timing as tm
from report import LABEL, Table, log

SINGLE_K = 2000  # targets of the single-call rows (the issue measured 400; more is steadier)


def single_rows(name: str, robot, tg: ikp.Targets, rtb: ikp.Outcome | None, table: Table) -> None:
    """One ``robot.ik(T)`` per target against its own solve: the kernel called directly on
    that one target (the same attempts, the same restart stream; for a chain with a closed
    form, which ``auto`` answers from, its kernel and the compiled check; on an S-R-S arm
    those at the arm angles of q0), one thread. The budget is
    1.5x the mean own solve plus 3 us. The one-thread batch's time per target is shown too
    (its targets draw other restart streams, so its mean differs by their luck)."""
    from kinchain import _backend
    from kinchain.ik import analytic, auto, numeric, registry, request, srs, srs_auto

    k = min(SINGLE_K, len(tg.T))
    sub = ikp.Targets(tg.Q[:k], tg.T[:k])
    seed = ikp.RESTART_SEEDS["kinchain"]
    solver = registry.get("auto")
    reqs = [request.make(robot.chain, solver, T, None, {"seed": seed}) for T in sub.T]
    box, reach = numeric.kernel_bounds(robot.chain)
    o = reqs[0].options
    none = np.zeros(robot.dof)
    nt = _backend.threads()
    _backend.set_threads(1)
    try:
        log(f"{name}: IK, {k} targets: own solves, single calls, a one-thread batch")
        own_t = []
        form = auto._form(robot.chain)  # auto answers from the closed form where there is one
        for r in reqs:
            args = (r.poses, r.weights, r.q0, o.kernel_opts, none, seed, 0, o.restarts, 0.0)
            t0 = time.perf_counter()
            if form is None:
                _backend.ik_solve(robot.chain.params, box, reach, *args, numeric._NEVER, None)
            elif isinstance(form, srs.SRS):  # its kernels at q0's arm angle (then others)
                srs_auto.solve(form, robot.chain, r, o.tol_position, o.tol_rotation)
            else:  # the closed form's kernel and the compiled check of its branches
                analytic.checked(robot.chain, r)
            own_t.append(time.perf_counter() - t0)
        single = ikp.kinchain_loop(robot, sub)
        batch = ikp.kinchain_batch(robot, sub, 5)
    finally:
        _backend.set_threads(nt)
    t = single.times
    assert t is not None
    own = float(np.mean(own_t))
    p50, p99 = np.percentile(t, [50, 99])
    budget = 1.5 * own + 3e-6
    cells = {
        "kinchain": f"mean {tm.fmt_time(single.mean)}, p50 {tm.fmt_time(p50)}, p99 "
        f"{tm.fmt_time(p99)}; own solve {tm.fmt_time(own)}; one-thread batch "
        f"{tm.fmt_time(batch.mean)}/target; {100 * single.success:.1f}% ok, {single.lies} lies"
    }
    vs = (
        f"single = own solve + {tm.fmt_time(single.mean - own)} (budget 1.5x + 3 us = "
        f"{tm.fmt_time(budget)}: {'met' if single.mean <= budget else 'NOT met'})"
    )
    if rtb is not None and rtb.times is not None:
        r = rtb.times[:k]
        cells["rtb_ets"] = (
            f"mean {tm.fmt_time(float(np.mean(r)))}, p50 {tm.fmt_time(float(np.median(r)))}, "
            f"p99 {tm.fmt_time(float(np.percentile(r, 99)))}"
        )
        vs += f"; {float(np.mean(r)) / single.mean:.1f}x lower mean than RTB ik_LM"
    table.add(f"{name}: IK single call robot.ik(T), {k} targets, time/call", cells, vs)


def ik_rows(name: str, ntg: int, outs: dict[str, ikp.Outcome], table: Table) -> None:
    kb, kl = outs["kinchain_batch"], outs["kinchain_loop"]
    peer_out = {k: o for k, o in outs.items() if not k.startswith("kinchain")}

    def pct(o):
        s = f"{100 * o.success:.1f}%"
        return s if o.n == ntg else s + f" [{o.n} targets]"

    succ = {"kinchain": f"batch {pct(kb)}; loop {pct(kl)}"}
    succ.update({k: pct(o) for k, o in peer_out.items()})
    walls = tm.Stat(tuple(w / kb.n for w in kb.batch_walls))
    mean = {
        "kinchain": f"batch {tm.fmt_time_stat(walls)} (wall/N, all cores); "
        f"loop {tm.fmt_time(kl.mean)}"
    }
    mean.update({k: tm.fmt_time(o.mean) for k, o in peer_out.items()})
    med = {"kinchain": f"loop {tm.fmt_time(kl.median)} (IQR {_iqr(kl)})"}
    med.update({k: f"{tm.fmt_time(o.median)} (IQR {_iqr(o)})" for k, o in peer_out.items()})
    lies = {"kinchain": f"batch {kb.lies}; loop {kl.lies}"}
    lies.update({k: ("n/a" if o.lies is None else str(o.lies)) for k, o in peer_out.items()})

    # versus: kinchain batched mean against the fastest peer mean, with success next to it
    vs = ""
    if peer_out:
        best = min(peer_out, key=lambda k: peer_out[k].mean)
        r = peer_out[best].mean / kb.mean
        vs = (
            f"batch mean {r:.2g}x lower than {LABEL[best]} ({100 * kb.success:.1f}% vs "
            f"{100 * peer_out[best].success:.1f}%)"
            if r >= 1
            else f"batch mean {1 / r:.2g}x HIGHER than {LABEL[best]} ({100 * kb.success:.1f}% vs "
            f"{100 * peer_out[best].success:.1f}%)"
        )
        rl = peer_out[best].mean / kl.mean
        vs += f"; loop mean {rl:.2g}x lower" if rl >= 1 else f"; loop mean {1 / rl:.2g}x HIGHER"
    table.add(f"{name}: IK {ntg} poses, success (independent check)", succ, "")
    table.add(f"{name}: IK, mean time/solve", mean, vs)
    table.add(f"{name}: IK, median time/solve", med, "")
    table.add(f"{name}: IK, lies (claimed success, failed check)", lies, "")


def _iqr(o: ikp.Outcome) -> str:
    q1, q3 = np.percentile(o.times, [25, 75])
    return f"{tm.fmt_time(q1)}–{tm.fmt_time(q3)}"
