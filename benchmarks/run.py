"""kinchain benchmark suite: kinchain and every installed peer, on the same work, in one run.

    python benchmarks/run.py [--quick] [--robots minibot7r,panda] [--ik-targets N]
                             [--batch N] [--output FILE]

Prints ONE markdown table (rows: FK / Jacobian of one configuration, FK / Jacobian of a batch,
numerical IK on random reachable poses, closed-form IK, import + first FK), then the notes that
say how each cell was measured, the correctness checks that ran before any timing, the machine
and the command. Progress goes to stderr, the report to stdout (and to --output if given).
See benchmarks/README.md.
"""

from __future__ import annotations

import argparse
import os
import shlex
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
# Benchmark the kinchain of THIS tree (../src), not whatever an editable install points at;
# fall back to an installed kinchain when the tree has no src/.
_SRC = os.path.join(os.path.dirname(HERE), "src")
if os.path.isdir(os.path.join(_SRC, "kinchain")):
    sys.path.insert(1, _SRC)
import analytic_ik  # noqa: E402
import dh_numpy  # noqa: E402
import ik_protocol as ikp  # noqa: E402
import ik_rows  # noqa: E402
import machine  # noqa: E402
import numpy as np  # noqa: E402
import peers as P  # noqa: E402
import startup  # noqa: E402
import timing as tm  # noqa: E402
import tree as trees  # noqa: E402
from report import PEER_KEYS, Table, log, throughput_cells, versus_rate, versus_time  # noqa: E402

import kinchain  # noqa: E402

VERIFY_SEED = 99
BATCH_SEED = 7


def settings(args) -> dict:
    quick = args.quick
    return dict(
        single_repeats=5 if quick else 15,
        single_target_s=0.05 if quick else 0.15,
        single_max_calls=10_000,
        batch_repeats=3 if quick else 15,
        batch=args.batch,
        # Python-loop peers are timed on a subset of the batch (throughput is per config)
        cap_pin=20_000 if quick else args.batch,
        cap_slow=500 if quick else 2_000,  # RTB DHRobot, ikpy FK
        cap_ets_jac=5_000 if quick else 20_000,
        ik_targets=args.ik_targets if args.ik_targets else (200 if quick else 10_000),
        pin_ik_targets=200 if quick else 1000,  # Pinocchio's CLIK loop is slow (~1-3 ms)
        ikpy_targets=100,
        ik_batch_repeats=3 if quick else 5,
        startup_runs=5,
        analytic_n=args.batch,
    )


# ----------------------------------------------------------------------------- per robot
def bench_robot(
    name: str, cfg: dict, present: dict, table: Table, notes: list[str], checks: list[str]
) -> None:
    robot = kinchain.load(name)
    tab = dh_numpy.DHTable.from_robot(robot)
    n = robot.dof
    impls: list[P.Peer] = [P.kinchain_peer(robot)]
    if "pin" in present:
        impls.append(P.build_pinocchio(tab, robot.lower, robot.upper))
    if "rtb" in present:
        impls.extend(P.build_rtb(tab, robot.lower, robot.upper, cfg["cap_slow"]))
    if "ikpy" in present:
        impls.append(P.build_ikpy(tab, robot.lower, robot.upper, cfg["cap_slow"]))
    impls.append(P.numpy_peer(tab))
    by = {p.key: p for p in impls}
    if "pin" in by:
        by["pin"].many_cap = cfg["cap_pin"]
    if "rtb_ets" in by:
        by["rtb_ets"].many_cap = None  # eval loops in C++: the full batch
    log(f"{name}: verifying kinchain, numpy and peers agree (FK 1e-12, Jacobian 1e-10)")
    checks.extend(P.verify(robot, tab, impls, np.random.default_rng(VERIFY_SEED)))
    for p in impls:
        for note in p.notes:
            if note not in notes:
                notes.append(note)

    q = np.ascontiguousarray(robot.home + 0.1 * np.sin(np.arange(1, n + 1)))  # (dof,) float64
    q = np.clip(q, robot.lower, robot.upper)

    # rows 1-2: one configuration
    for what, attr, unit in (("FK", "fk", "4x4"), ("Jacobian", "jac", f"6x{n}")):
        funcs = {p.key: (getattr(p, attr), q) for p in impls if getattr(p, attr) is not None}
        log(f"{name}: {what} of one configuration ({len(funcs)} implementations)")
        st = tm.time_group(
            funcs, cfg["single_repeats"], cfg["single_target_s"], cfg["single_max_calls"]
        )
        table.add(
            f"{name}: {what}, 1 config ({unit}), time/call",
            {k: tm.fmt_time_stat(s) for k, s in st.items()},
            versus_time(st),
        )

    # rows 3-4: a batch
    rng = np.random.default_rng(BATCH_SEED)
    N = cfg["batch"]
    Q = np.ascontiguousarray(robot.lower + (robot.upper - robot.lower) * rng.random((N, n)))
    for what, attr in (("FK", "fk_many"), ("Jacobian", "jac_many")):
        funcs = {}
        for p in impls:
            f = getattr(p, attr)
            if f is None:
                continue
            cap = cfg["cap_ets_jac"] if (p.key == "rtb_ets" and attr == "jac_many") else p.many_cap
            funcs[p.key] = (f, Q if cap is None or cap >= N else Q[:cap])
        log(
            f"{name}: {what} of {N} configurations "
            + ", ".join(f"{k}:{len(a)}" for k, (_, a) in funcs.items())
        )
        st = tm.time_batch(funcs, cfg["batch_repeats"])
        cells, rates = throughput_cells(st, {k: len(a) for k, (_, a) in funcs.items()}, N)
        table.add(f"{name}: {what}, {N:,} configs, throughput", cells, versus_rate(rates))

    # row 5: numerical IK
    tg = ikp.sample_targets(robot, cfg["ik_targets"])
    outs: dict[str, ikp.Outcome] = {}
    log(f"{name}: IK, kinchain batched ({len(tg.T)} targets)")
    outs["kinchain_batch"] = ikp.kinchain_batch(robot, tg, cfg["ik_batch_repeats"])
    log(f"{name}: IK, kinchain per-target loop")
    outs["kinchain_loop"] = ikp.kinchain_loop(robot, tg)
    if "pin" in by:
        m = min(cfg["pin_ik_targets"], len(tg.T))
        log(f"{name}: IK, Pinocchio CLIK ({m} targets)")
        outs["pin"] = ikp.pin_clik(robot, by["pin"], ikp.Targets(tg.Q[:m], tg.T[:m]))
    if "rtb_ets" in by:
        log(f"{name}: IK, RTB ik_LM")
        outs["rtb_ets"] = ikp.rtb_lm(robot, by["rtb_ets"], tg)
    if "ikpy" in by:
        m = min(cfg["ikpy_targets"], len(tg.T))
        log(f"{name}: IK, ikpy ({m} targets)")
        outs["ikpy"] = ikp.ikpy_frame(robot, by["ikpy"], tg, m)
    ik_rows.ik_rows(name, len(tg.T), outs, table)
    ik_rows.single_rows(name, robot, tg, outs.get("rtb_ets"), table)
    for o in outs.values():
        extra = ", ".join(f"{a} {b:.3g}" for a, b in o.extra.items())
        if extra:
            notes.append(f"{name}: IK {o.solver}: mean per target: {extra}")


# ----------------------------------------------------------------------------- rows 6, 7
def bench_analytic(cfg: dict, table: Table, checks: list[str]) -> None:
    prob = analytic_ik.Problems(cfg["analytic_n"], BATCH_SEED)
    log("closed-form IK: verifying every branch")
    checks.extend(prob.verify())
    N = cfg["analytic_n"]
    for name, (fk_, fn, one, batch) in prob.cases().items():
        log(f"closed-form IK: {name}")
        st = tm.time_group(
            {"kinchain": (fk_, one), "numpy": (fn, one)},
            cfg["single_repeats"],
            cfg["single_target_s"],
            cfg["single_max_calls"],
        )
        table.add(
            f"closed form {name}: 1 solve (both branches), time/call",
            {k: tm.fmt_time_stat(s) for k, s in st.items()},
            "no peer has one",
        )
        st = tm.time_batch({"kinchain": (fk_, batch), "numpy": (fn, batch)}, cfg["batch_repeats"])
        table.add(
            f"closed form {name}: {N:,} solves, throughput",
            {k: tm.fmt_rate_stat(s, N) for k, s in st.items()},
            "no peer has one",
        )


def bench_startup(cfg: dict, table: Table, notes: list[str]) -> None:
    log("import + first FK in fresh processes")
    snip, floor, bare, parts = startup.measure(cfg["startup_runs"])
    table.add(
        "import kinchain + first FK, fresh process (wall)",
        {
            "kinchain": tm.fmt_time_stat(snip),
            "numpy": f"`import numpy` alone: {tm.fmt_time_stat(floor)}",
        },
        f"target < 0.5 s (the interpreter alone: {tm.fmt_time_stat(bare)})",
    )
    notes.append(
        f'startup: `python -c "{startup.SNIPPET}"`, median of {cfg["startup_runs"]} after one '
        f"warm-up run; wall time includes interpreter start and exit. In-process breakdown "
        f"(median): import numpy {tm.fmt_time(parts[0])}, import kinchain "
        f"{tm.fmt_time(parts[1])}, kinchain.load {tm.fmt_time(parts[2])}, first fk "
        f"{tm.fmt_time(parts[3])}"
    )


# ----------------------------------------------------------------------------- main
def wait_quiet(max_s: float, threshold: float) -> None:
    t0 = time.monotonic()
    while True:
        load = os.getloadavg()[0]
        if load < threshold:
            log(f"load average {load:.2f} < {threshold}: starting")
            return
        if time.monotonic() - t0 >= max_s:
            log(f"load average still {load:.2f} after {max_s:.0f} s: starting anyway")
            return
        log(f"load average {load:.2f} >= {threshold}: waiting")
        time.sleep(min(30.0, max(1.0, max_s - (time.monotonic() - t0))))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--quick",
        action="store_true",
        help="fewer repeats, 200 IK targets, smaller Python-loop subsets (< ~3 min)",
    )
    ap.add_argument(
        "--robots",
        default="minibot7r,panda,iiwa14,ur5",
        help="comma-separated built-in robots (default minibot7r,panda,iiwa14,ur5)",
    )
    ap.add_argument(
        "--ik-targets",
        type=int,
        default=None,
        help="IK targets per robot (default 10000, 200 with --quick; Pinocchio: 1000, ikpy: 100)",
    )
    ap.add_argument(
        "--batch",
        type=int,
        default=100_000,
        help="configurations in the batched rows (default 100000)",
    )
    ap.add_argument("--output", default=None, help="also write the report to this file")
    ap.add_argument(
        "--wait-quiet",
        type=float,
        default=0.0,
        metavar="SECONDS",
        help="first wait up to SECONDS for the 1-min load average to drop below "
        "--quiet-load (default: do not wait)",
    )
    ap.add_argument("--quiet-load", type=float, default=0.5)
    args = ap.parse_args(argv)
    robots = [r.strip() for r in args.robots.split(",") if r.strip()]
    unknown = [r for r in robots if r not in kinchain.builtin_names()]
    if unknown or not robots:  # one line, no usage block: `kinchain bench` passes it on
        known = ", ".join(kinchain.builtin_names())
        what = ", ".join(map(repr, unknown)) or "an empty list"
        print(f"run.py: error: --robots: {what} is not a built-in robot; built-ins: {known}",
              file=sys.stderr)  # fmt: skip
        return 2
    cfg = settings(args)
    source_at_import = machine.source_state()  # what this process imported and will measure
    if args.wait_quiet > 0:
        wait_quiet(args.wait_quiet, args.quiet_load)
    t_start = time.perf_counter()
    load_before = machine.load_average()

    present, missing = P.available()
    for m in missing:
        log("note: " + m)
    table = Table()
    notes: list[str] = [f"note: {m}" for m in missing]
    checks: list[str] = []
    for name in robots:
        bench_robot(name, cfg, present, table, notes, checks)
    bench_analytic(cfg, table, checks)
    trees.bench(cfg, present, table, notes, checks)
    bench_startup(cfg, table, notes)

    needs = {"pin": "pin", "rtb": "rtb", "rtb_ets": "rtb", "ikpy": "ikpy"}
    cols = ["kinchain"] + [k for k in PEER_KEYS if needs[k] in present] + ["numpy"]
    elapsed = time.perf_counter() - t_start
    cmd = "python " + " ".join(
        shlex.quote(a) for a in [os.path.relpath(sys.argv[0])] + (argv or sys.argv[1:])
    )
    out = [
        table.markdown(cols),
        "",
        "Cells: median over repeats, (min–max of the repeat values) in the same unit; "
        "throughput in M configs (or solves) per second; [k configs] = a Python-loop peer "
        "timed on the first k configurations of the batch; — = not applicable / no such API.",
        "",
        "How each column was measured:",
        *[f"- {x}" for x in notes],
        f"- IK protocol: targets = kinchain FK of q uniform within the limits (sampling seed "
        f"{ikp.SAMPLING_SEED}); restart seeds kinchain {ikp.RESTART_SEEDS['kinchain']}, "
        f"Pinocchio {ikp.RESTART_SEEDS['pin']}, ikpy {ikp.RESTART_SEEDS['ikpy']} (RTB: not "
        f"settable, see ik_protocol.rtb_lm); every solver starts at home; success = independent "
        f"FK within {ikp.POS_TOL:g} m and {ikp.ROT_TOL:g} rad of the target and joints within "
        f"limits (numpy DH product for kinchain, kinchain fk for peers). Pinocchio CLIK: "
        f"{ikp.PIN_MAX_ITER} iterations x (1 + {ikp.PIN_RESTARTS}) starts, |log6| < "
        f"{ikp.PIN_EPS:g}, damping {ikp.PIN_DAMP:g}; RTB ik_LM: tol {ikp.RTB_TOL:g}, ilimit "
        f"{ikp.RTB_ILIMIT}, slimit {ikp.RTB_SLIMIT}, joint_limits=True; ikpy: "
        f"{cfg['ikpy_targets']} targets only (slow), 1 + {ikp.IKPY_RESTARTS} starts, "
        f"tol {ikp.IKPY_TOL:g}.",
        "",
        "Correctness checks run before timing:",
        *[f"- {x}" for x in checks],
        "",
        "Machine:",
        *[f"- {x}" for x in machine.describe(present, source_at_import)],
        f"- load average (1, 5, 15 min): {load_before} at start, {machine.load_average()} at end; "
        f"run took {elapsed:.0f} s",
        "",
        f"Command: `{cmd}`"
        + (f" (PYTHONPATH={os.environ['PYTHONPATH']})" if os.environ.get("PYTHONPATH") else ""),
    ]
    report = "\n".join(out)
    print(report)
    if args.output:
        with open(args.output, "w") as fh:
            fh.write(report + "\n")
    log(f"done in {elapsed:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
