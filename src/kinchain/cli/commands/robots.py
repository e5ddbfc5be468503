"""``kinchain robots``: the built-in robots, one line each."""

from __future__ import annotations

from ...io.loading import builtin_names, load
from ..arguments import Args, Subparsers, add_command


def register(subparsers: Subparsers) -> None:
    add_command(
        subparsers, "robots", run, "list the built-in robots: name, dof, convention, source"
    )


def run(args: Args) -> int:
    print(f"{'name':<15} {'dof':>3}  {'convention':<10}  source")
    for r in (load(n) for n in builtin_names()):
        print(f"{r.name:<15} {r.dof:>3}  {r.convention or '-':<10}  {r.source}")
    return 0
