"""``kinchain bench``: runs ``benchmarks/run.py`` of a source checkout with the command line
as given (:func:`kinchain.cli.main` hands every argument on; the parser here lists run.py's
options for ``--help``)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from ...errors import KinchainError
from ..arguments import Args, Subparsers, add_command, flag

# where `kinchain bench` looks for the benchmarks: the current folder, then the source
# checkout kinchain runs from (an editable install; this file is
# src/kinchain/cli/commands/bench.py in it)
BENCH_SCRIPTS = (Path("benchmarks/run.py"), Path(__file__).parents[4] / "benchmarks" / "run.py")
HELP = (
    "benchmarks against the installed peers (Pinocchio, Robotics Toolbox, ikpy): runs"
    " benchmarks/run.py of a source checkout, which prints one markdown table. A full run"
    " takes several minutes (the IK rows dominate), --quick under about 3 minutes"
)


def register(subparsers: Subparsers) -> None:
    p = add_command(subparsers, "bench", run, HELP)
    h = "fewer repeats, 200 IK targets, smaller Python-loop subsets (under about 3 minutes)"
    flag(p, "--quick", h)
    h = "comma-separated built-in robots (default minibot7r,panda,iiwa14,ur5)"
    p.add_argument("--robots", metavar="NAMES", help=h)
    h = "IK targets per robot (default 10000, 200 with --quick; Pinocchio 1000, ikpy 100)"
    p.add_argument("--ik-targets", type=int, metavar="N", help=h)
    p.add_argument("--batch", type=int, metavar="N", help="batch size of the batched rows (100000)")
    p.add_argument("--output", metavar="FILE", help="also write the report to FILE")
    h = "first wait up to SECONDS for the 1-minute load average to drop below --quiet-load"
    p.add_argument("--wait-quiet", type=float, metavar="SECONDS", help=h)
    h = "load average that counts as quiet for --wait-quiet (default 0.5)"
    p.add_argument("--quiet-load", type=float, metavar="LOAD", help=h)


def run(args: Args) -> int:
    for script in BENCH_SCRIPTS:
        if script.is_file():
            print(f"running {sys.executable} {script}", flush=True)
            return subprocess.call([sys.executable, str(script), *args.extra])
    raise KinchainError(
        "benchmarks/run.py not found (looked in the current folder and beside the installed "
        "package): the benchmarks come with kinchain's source checkout; run `kinchain bench` "
        "in it"
    )
