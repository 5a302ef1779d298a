"""Atomic file writes: a temp file in the same folder, fsynced, then renamed into place, so an
interrupted run never leaves a truncated file."""

from __future__ import annotations

import os
import tempfile
from typing import Callable


def atomic_write(path: "str | os.PathLike[str]", write: Callable, mode: str = "w") -> None:
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".ocqs-", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, mode, **({} if "b" in mode else {"encoding": "utf-8", "newline": ""})) as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        # mkstemp creates the file private (0600); give it the mode a plain open() would have
        # (the existing file's, else 0666 less the umask), so an export stays readable by others
        try:
            mode_bits = os.stat(path).st_mode & 0o7777
        except FileNotFoundError:
            umask = os.umask(0)
            os.umask(umask)
            mode_bits = 0o666 & ~umask
        os.chmod(tmp, mode_bits)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def atomic_write_text(path: "str | os.PathLike[str]", text: str) -> None:
    atomic_write(path, lambda f: f.write(text))
