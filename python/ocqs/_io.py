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
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def atomic_write_text(path: "str | os.PathLike[str]", text: str) -> None:
    atomic_write(path, lambda f: f.write(text))
