"""``kinchain workspace``: a scatter picture of end-effector positions sampled within the
joint limits (:func:`kinchain.plot.plot_workspace`)."""

from __future__ import annotations

from ...errors import InputError
from ..arguments import PICTURE_HELP, Args, Subparsers, add_command, load, picture


def register(subparsers: Subparsers) -> None:
    h = "scatter end-effector positions sampled within the joint limits"
    p = add_command(subparsers, "workspace", run, h, robot=True)
    p.add_argument("-o", "--output", required=True, help=PICTURE_HELP)
    p.add_argument("--samples", type=int, default=20000, help="number of samples (20000)")
    p.add_argument("--seed", type=int, default=0, help="seed of the sampling (default 0)")


def run(args: Args) -> int:
    from ... import plot

    robot = load(args)
    if args.seed < 0:
        raise InputError(f"--seed must be a non-negative integer, got {args.seed}")
    if args.samples < 1:
        raise InputError(f"--samples must be a positive integer, got {args.samples}")
    out = picture(args.output)
    plot.plot_workspace(robot, args.samples, out.path, args.seed)
    n, seed = args.samples, args.seed
    print(f"{out.written()}: {n} end-effector positions of {robot.name} (seed {seed})")
    return 0
