"""The checkpoint file of a reachability map being computed: the map as the run started,
then one record appended per finished chunk, so saving a chunk costs the chunk, not the map.

Layout (docs/scale.md, "Reachability maps", describes it for users; the structs below
are its definition): ``MAGIC``, the header's length and the header (JSON of ``KEYS``); the
base (``centers``, ``reachability``, ``manipulability`` as float64, NaN where not done);
then one record a chunk: ``RECORD`` (start, count), the chunk's values, ``TAIL`` (the
CRC-32 of the record's bytes before it).

The base is written atomically (:func:`kinchain.io.files.write_atomically`): the file is whole
or the old one. A record is one ``write`` of its bytes, so a crash or a
kill can tear only the last record: :func:`read` keeps the records up to the first one that
is short or fails its CRC, and the chunk it held is solved again.
"""

from __future__ import annotations

import json
import os
import struct
import zlib
from typing import Any, BinaryIO

import numpy as np

from .files import write_atomically

MAGIC = b"KCRMAP\x00\x01"
HEAD = struct.Struct("<8sQ")  # magic, header length
RECORD = struct.Struct("<qq")  # start, count
TAIL = struct.Struct("<I4x")  # CRC-32 of the record, padding
KEYS = ("robot", "resolution", "orientations", "seed", "chunk", "voxels")
F8 = np.dtype("<f8")


def is_checkpoint(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` starts with this format's magic bytes."""
    with open(path, "rb") as f:
        return f.read(len(MAGIC)) == MAGIC


class Checkpoint:
    """An open checkpoint file that finished chunks are appended to; close it when done."""

    def __init__(self, f: BinaryIO, voxels: int) -> None:
        self._f, self.voxels = f, voxels

    def append(self, start: int, reachability: np.ndarray, manipulability: np.ndarray) -> int:
        """Append the record of the chunk of voxels ``start ...``; return its size in bytes."""
        r, w = np.asarray(reachability, F8), np.asarray(manipulability, F8)
        body = RECORD.pack(start, len(r)) + r.tobytes() + w.tobytes()
        data = body + TAIL.pack(zlib.crc32(body))
        self._f.write(data)  # one write: only the last record can be torn
        self._f.flush()
        return len(data)

    def close(self) -> None:
        self._f.close()


def create(
    path: str | os.PathLike[str],
    meta: dict[str, Any],
    centers: np.ndarray,
    reachability: np.ndarray,
    manipulability: np.ndarray,
) -> Checkpoint:
    """Write the header and the base of a map atomically over ``path`` and return the file
    open for :meth:`Checkpoint.append`. ``meta`` holds ``KEYS`` but ``voxels``."""
    header = json.dumps({**{k: meta[k] for k in KEYS[:-1]}, "voxels": len(centers)}).encode()
    header += b" " * (-len(header) % 8)
    with write_atomically(path) as f:
        f.write(HEAD.pack(MAGIC, len(header)) + header)
        for a in (centers, reachability, manipulability):
            f.write(np.ascontiguousarray(a, F8).data)  # the array's own bytes, no copy
    return Checkpoint(open(path, "ab"), len(centers))  # noqa: SIM115 (closed by the caller)


def read(path: str | os.PathLike[str]) -> tuple[dict[str, Any], np.ndarray, np.ndarray, np.ndarray]:
    """(header, centers, reachability, manipulability) of a checkpoint: the base with every
    whole record applied, up to the first torn one. ValueError if it is not a checkpoint."""
    with open(path, "rb") as f:
        magic, n = HEAD.unpack(f.read(HEAD.size).ljust(HEAD.size, b"\0"))
        if magic != MAGIC:
            raise ValueError("not a kinchain reachability checkpoint (wrong magic bytes)")
        meta = json.loads(f.read(n))
        if not (isinstance(meta, dict) and set(meta) == set(KEYS) and _typed(meta)):
            raise ValueError(f"the header must hold {', '.join(KEYS)}, got {meta!r:.200}")
        v = meta["voxels"]
        centers = _floats(f, 3 * v).reshape(v, 3)
        reachability, manipulability = _floats(f, v), _floats(f, v)
        while (record := _record(f, v)) is not None:
            start, r, w = record
            reachability[start : start + len(r)] = r
            manipulability[start : start + len(w)] = w
    return meta, centers, reachability, manipulability


def _typed(meta: dict[str, Any]) -> bool:
    """Whether the header's values have their types (a string, a number, counts)."""
    counts = all(type(meta[k]) is int and meta[k] >= 0 for k in KEYS[2:])
    number = type(meta["resolution"]) in (int, float)
    return isinstance(meta["robot"], str) and number and counts and meta["voxels"] >= 1


def _floats(f: BinaryIO, n: int) -> np.ndarray:
    """The next ``n`` float64 of ``f``, read into a new writable array."""
    a = np.fromfile(f, F8, n)
    if len(a) != n:
        raise ValueError(f"the base is cut short ({8 * len(a)} of {8 * n} bytes)")
    return a.astype(np.float64, copy=False)


def _record(f: BinaryIO, voxels: int) -> tuple[int, np.ndarray, np.ndarray] | None:
    """The next whole record, or None at the end of the file or at a torn record."""
    head = f.read(RECORD.size)
    if len(head) < RECORD.size:
        return None
    start, count = RECORD.unpack(head)
    if not (count >= 1 and 0 <= start <= voxels - count):
        return None
    data = f.read(16 * count + TAIL.size)
    if len(data) < 16 * count + TAIL.size:
        return None
    body = data[: 16 * count]
    (crc,) = TAIL.unpack(data[16 * count :])
    if crc != zlib.crc32(head + body):
        return None
    values = np.frombuffer(body, F8)
    return start, values[:count].astype(np.float64), values[count:].astype(np.float64)
