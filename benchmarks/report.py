"""The benchmark report: its columns, the table, the "versus best peer" cells, progress."""

from __future__ import annotations

import sys
import time

import timing as tm

COLUMNS = [  # key, header
    ("kinchain", "kinchain"),
    ("pin", "Pinocchio"),
    ("rtb", "RTB DHRobot"),
    ("rtb_ets", "RTB ETS (C++)"),
    ("ikpy", "ikpy"),
    ("numpy", "plain numpy"),
]
PEER_KEYS = ("pin", "rtb", "rtb_ets", "ikpy")  # "best peer" = best of these (not numpy)
LABEL = dict(COLUMNS)


def log(msg: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


class Table:
    def __init__(self) -> None:
        self.rows: list[tuple[str, dict[str, str], str]] = []

    def add(self, label: str, cells: dict[str, str], versus: str = "") -> None:
        self.rows.append((label, cells, versus))

    def markdown(self, present: list[str]) -> str:
        cols = [(k, h) for k, h in COLUMNS if k in present]
        head = "| row | " + " | ".join(h for _, h in cols) + " | kinchain vs best peer |"
        sep = "|---|" + "---|" * len(cols) + "---|"
        lines = [head, sep]
        for label, cells, versus in self.rows:
            lines.append(
                f"| {label} | "
                + " | ".join(cells.get(k, "—") for k, _ in cols)
                + f" | {versus or '—'} |"
            )
        return "\n".join(lines)


def versus_time(stats: dict[str, tm.Stat]) -> str:
    """kinchain's median time against the fastest peer's: 'x slower/faster than'."""
    peers = {k: s.median for k, s in stats.items() if k in PEER_KEYS}
    if "kinchain" not in stats or not peers:
        return ""
    best = min(peers, key=peers.get)
    r = stats["kinchain"].median / peers[best]
    if abs(r - 1) < 0.05:
        return f"on par with {LABEL[best]} (time ratio {r:.2f})"
    word = "slower" if r > 1 else "faster"
    f = r if r > 1 else 1 / r
    return f"{f:.2g}x {word} than {LABEL[best]} (time ratio {r:.2f})"


def versus_rate(rates: dict[str, float]) -> str:
    peers = {k: v for k, v in rates.items() if k in PEER_KEYS}
    if "kinchain" not in rates or not peers:
        return ""
    best = max(peers, key=peers.get)
    r = rates["kinchain"] / peers[best]
    return (
        f"{r:.3g}x the throughput of {LABEL[best]}"
        if r >= 1
        else f"{1 / r:.3g}x LOWER throughput than {LABEL[best]}"
    )


def throughput_cells(
    stats: dict[str, tm.Stat], sizes: dict[str, int], n: int
) -> tuple[dict[str, str], dict[str, float]]:
    """(cells, rates) of batch timings: each column's throughput over its ``sizes[k]``
    configurations, marked ``[k configs]`` where a peer ran fewer than the batch's ``n``."""
    cells, rates = {}, {}
    for k, s in stats.items():
        m = sizes[k]
        cells[k] = tm.fmt_rate_stat(s, m) + ("" if m == n else f" [{m} configs]")
        rates[k] = m / s.median
    return cells, rates
