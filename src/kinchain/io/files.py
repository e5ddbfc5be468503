"""Reading a file whole, safely: only a regular file (a named pipe would block, a device such
as /dev/zero never end), and no more than a stated size, checked before and while reading;
and writing one whole or not at all (:func:`write_atomically`)."""

from __future__ import annotations

import contextlib
import os
import stat
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

from ..errors import RobotFileError

MAX_ROBOT_FILE = 256 * 2**20  # bytes: the largest URDF in example-robot-data is ~2 MB

KINDS = (  # stat test, what the path is
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISFIFO, "a named pipe"),
    (stat.S_ISSOCK, "a socket"),
)


def kind(mode: int) -> str:
    """What a path of ``st_mode`` ``mode`` is, in words ("a named pipe", ...)."""
    return next((what for test, what in KINDS if test(mode)), "not a regular file")


def read_bytes(path: Path, what: str, limit: int | None = None) -> bytes:
    """The contents of the regular file ``path`` (a symbolic link is followed), at most
    ``limit`` bytes (MAX_ROBOT_FILE by default); a RobotFileError naming the file and saying
    what it is otherwise.

    The file is opened without blocking (a named pipe with no writer would block an ordinary
    open) and checked on the open descriptor, so what is read is what was checked."""
    limit = MAX_ROBOT_FILE if limit is None else limit
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise RobotFileError(f"{path}: cannot read {what}: {exc.strerror}") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise RobotFileError(f"{path}: is {kind(mode)}, not a {what}")
        with os.fdopen(fd, "rb", buffering=0, closefd=False) as f:
            data = f.read(limit + 1)
    except OSError as exc:
        raise RobotFileError(f"{path}: cannot read {what}: {exc.strerror}") from None
    finally:
        os.close(fd)
    if len(data) > limit:
        raise RobotFileError(f"{path}: larger than {limit:,} bytes; not a {what}")
    return data


@contextlib.contextmanager
def replacing(path: str | os.PathLike[str]) -> Iterator[Path]:
    """A new file beside ``path`` to write its new contents into, under another name: renamed
    over ``path`` (one atomic step, an existing file's permissions kept, a new one's from the
    umask) when the block ends normally, so that a reader or a crash sees the old file or the
    new one whole; removed when the block raises (an error or a Ctrl-C), the old file left as
    it was. A reader of the old file, such as a memory map of it, keeps its old contents."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o666))
    try:
        yield tmp
        with contextlib.suppress(FileNotFoundError):
            tmp.chmod(stat.S_IMODE(path.stat().st_mode))
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


@contextlib.contextmanager
def write_atomically(path: str | os.PathLike[str]) -> Iterator[BinaryIO]:
    """A binary file to write ``path``'s new contents into (:func:`replacing`), flushed to the
    disk before it is renamed over ``path``."""
    with replacing(path) as tmp, open(tmp, "wb") as f:
        yield f
        f.flush()
        os.fsync(f.fileno())
