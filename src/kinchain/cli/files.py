"""Files the ``kinchain`` command line reads and writes, checked before any work.

Output files (``-o``/``--output``): the suffix names the format (pictures: a format
matplotlib writes, ``.png`` added when there is none; ``fk --output``: ``.csv`` or
``.npy``); the folder must exist and be writable; the path must not be a directory, a
symbolic link (kinchain never writes through one) or anything but a regular file. An
existing regular file is replaced, and the command says so. Batch outputs are staged
(:meth:`Output.staged`): written beside the destination and moved onto it when whole, so
an output may name the input file and an error leaves the old file as it was. Input files
(``--input``) must be regular files; a directory or a device is named as what it is.
"""

from __future__ import annotations

import contextlib
import os
import stat
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..io.files import kind as _kind
from ..io.files import replacing


def input_file(path: str, what: str) -> Path:
    """``path`` as a readable regular file, or an InputError saying what it is instead."""
    p = Path(path)
    try:
        mode = p.stat().st_mode
    except FileNotFoundError:
        raise InputError(f"{path}: no such file ({what})") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read it ({exc.strerror})") from None
    if not stat.S_ISREG(mode):
        raise InputError(f"{path}: is {_kind(mode)}, not a file ({what})")
    if not os.access(p, os.R_OK):
        raise InputError(f"{path}: cannot read it (permission denied)")
    return p


@dataclass(frozen=True)
class Output:
    """A checked output file: its path and whether writing it replaces an existing file."""

    path: Path
    replaces: bool

    def written(self) -> str:
        """``wrote PATH``, or ``replaced PATH`` where a file was there before."""
        return f"{'replaced' if self.replaces else 'wrote'} {self.path}"

    def staged(self) -> contextlib.AbstractContextManager[Path]:
        """A new file beside ``path`` to write instead of it, renamed onto ``path`` when
        the block ends normally and removed when it raises (:func:`kinchain.io.files.replacing`)."""
        return replacing(self.path)


def output_file(path: str, formats: dict[str, str], default: str | None = None) -> Output:
    """Where to write: ``path`` checked (see the module docstring) and, without a suffix,
    given ``default``. ``formats`` maps the allowed suffixes (no dot) to their names."""
    p = Path(path)
    if p.is_dir() and not p.is_symlink():
        example = p / f"out.{default or sorted(formats)[0]}"
        raise InputError(f"{path}: is a directory; name a file in it, e.g. {example}")
    suffix = p.suffix.lower().lstrip(".")
    if not suffix:
        if default is None:
            raise InputError(f"{path}: no suffix; name the format: {_listed(formats)}")
        p, suffix = p.with_name(p.name + "." + default), default
    if suffix not in formats:
        raise InputError(f"{path}: unknown format {suffix!r}; use one of {_listed(formats)}")
    folder = p.parent
    if not folder.is_dir():
        raise InputError(f"{p}: folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(f"{p}: cannot write in folder {str(folder)!r} (permission denied)")
    if p.is_symlink():
        raise InputError(f"{p}: is a symbolic link; kinchain does not write through links")
    replaces = p.exists()
    if replaces:
        mode = p.stat().st_mode
        if not stat.S_ISREG(mode):
            raise InputError(f"{p}: is {_kind(mode)}; name a regular file")
        if not os.access(p, os.W_OK):
            raise InputError(f"{p}: cannot replace it (permission denied)")
    return Output(p, replaces)


def _listed(formats: dict[str, str]) -> str:
    return ", ".join(f".{s}" for s in sorted(formats))
