"""What the numbers were measured on: CPU, cores, load, Python and library versions."""

from __future__ import annotations

import os
import platform
import subprocess
import sys

import numpy as np


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def load_average() -> str:
    try:
        return " ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        return "n/a"


def describe(peer_versions: dict[str, str], source_at_start: str | None = None) -> list[str]:
    import kinchain

    now = source_state()
    if source_at_start is None or source_at_start == now:
        source = now
    else:
        source = (
            f"{source_at_start} when imported (what was measured); it changed to {now} "
            "during the run"
        )

    from kinchain import _ckernels

    lines = [
        f"CPU: {cpu_model()}; cores: {os.cpu_count()} (kinchain's C kernels: "
        f"{_ckernels.threads()} threads)",
        f"OS: {platform.platform()}",
        f"Python {platform.python_version()} ({sys.executable}); numpy {np.__version__}; "
        f"kinchain {kinchain.__version__} (C kernels built by {_compiler()})",
        "peers: " + (", ".join(f"{k} {v}" for k, v in peer_versions.items()) or "none installed"),
        f"kinchain source: {source}",
        f"OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE', '(unset)')}",
    ]
    return lines


def source_state() -> str:
    """Where kinchain was imported from, and its git commit (+ whether src/ has edits)."""
    import kinchain

    pkg = os.path.dirname(os.path.abspath(kinchain.__file__))
    try:
        head = subprocess.run(
            ["git", "-C", pkg, "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", pkg, "status", "--porcelain", "--", "."],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return pkg
    return f"{pkg} at git {head}" + (" + uncommitted changes" if dirty else " (clean)")


def _compiler() -> str:
    import sysconfig

    return (sysconfig.get_config_var("CC") or "the default C compiler").split()[0]
