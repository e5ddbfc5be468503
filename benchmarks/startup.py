"""Row 7: import kinchain + the first FK call, in a fresh interpreter (cold process, warm disk):
``python -c "import kinchain, numpy; r = kinchain.load('minibot7r'); r.fk(r.home)"``, one
untimed warm-up run (it warms the page cache), then the median of ``runs`` timed runs. The wall
time includes interpreter start and exit, as a user running a script sees it;
``python -c "import numpy"`` and ``python -c "pass"`` are timed the same way as floors.
"""

from __future__ import annotations

import os
import subprocess
import sys

from timing import Stat, clock

SNIPPET = "import kinchain, numpy; r = kinchain.load('minibot7r'); r.fk(r.home)"
FLOOR = "import numpy"
BARE = "pass"
# in-process breakdown, printed by the child: import numpy | import kinchain | load | first fk
BREAKDOWN = (
    "import time; c = time.perf_counter; t0 = c()\n"
    "import numpy; t1 = c()\n"
    "import kinchain; t2 = c()\n"
    "r = kinchain.load('minibot7r'); t3 = c()\n"
    "r.fk(r.home); t4 = c()\n"
    "print(t1 - t0, t2 - t1, t3 - t2, t4 - t3)\n"
)


def _env() -> dict:
    """The parent's environment, with kinchain's source dir on PYTHONPATH if it came from one."""
    import kinchain

    env = dict(os.environ)
    src = os.path.dirname(os.path.dirname(os.path.abspath(kinchain.__file__)))
    env["PYTHONPATH"] = os.pathsep.join(p for p in (src, env.get("PYTHONPATH")) if p)
    return env


def _run(code: str, env: dict) -> float:
    t0 = clock()
    subprocess.run(
        [sys.executable, "-c", code],
        env=env,
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    return clock() - t0


def measure(runs: int = 5) -> tuple[Stat, Stat, Stat, list[float]]:
    """(snippet wall times, `import numpy` wall times, bare interpreter wall times, median
    in-process breakdown [s])."""
    env = _env()
    _run(SNIPPET, env)  # warm-up: warms the page cache
    _run(FLOOR, env)
    snip, floor, bare, parts = [], [], [], []
    for _ in range(runs):
        snip.append(_run(SNIPPET, env))
        floor.append(_run(FLOOR, env))
        bare.append(_run(BARE, env))
        out = subprocess.run(
            [sys.executable, "-c", BREAKDOWN], env=env, check=True, capture_output=True, text=True
        ).stdout.split()
        parts.append([float(v) for v in out])
    med = [sorted(col)[len(col) // 2] for col in zip(*parts)]
    return Stat(tuple(snip)), Stat(tuple(floor)), Stat(tuple(bare)), med
