"""Every file the package writes goes through :func:`atomic_write`.

What a path names decides how it is written:

- ``"-"``: standard output, directly.
- A regular file, or a name that does not exist yet: atomically. The data go to a temp file
  ``.ocqs-<name>.<random>.tmp`` in the same folder, are fsynced, take the mode (and, when
  allowed, the owner) of the file they replace — or the mode a plain ``open`` would give a new
  file — and are renamed over it. A reader never sees a half-written file; an error, Ctrl-C or
  SIGTERM during the write removes the temp file and leaves the old file as it was.
- A symlink: followed (a chain too) and its target written as above; the link stays a link.
- Anything else that exists (a FIFO, a character device such as ``/dev/null`` or ``/dev/stdout``,
  a socket): opened and written directly, as a shell redirection would.
- A directory, a read-only file, a missing folder: refused with :class:`ocqs.TaskError` naming
  the path as given (never the temp name), before anything is written.

``kill -9`` (or a power cut) mid-write cannot be caught: it can leave a ``.ocqs-*.tmp`` file
beside the target, never a damaged target. Such a file is safe to delete; temp files of this
process still present at interpreter exit (a thread stopped mid-write) are removed then.
"""

from __future__ import annotations

import atexit
import os
import signal
import stat
import sys
import tempfile
import threading
from contextlib import contextmanager
from typing import Callable, Iterator, Set

from .errors import TaskError

#: Temp files of this process being written (removed at exit if a write never finished).
_PENDING: Set[str] = set()
_PENDING_LOCK = threading.Lock()

#: Exit status of a process ended by SIGTERM (128 + the signal number), as a shell reports it.
SIGTERM_EXIT = 128 + signal.SIGTERM


def _remove_pending() -> None:
    with _PENDING_LOCK:
        for tmp in list(_PENDING):
            try:
                os.unlink(tmp)
            except OSError:
                pass
        _PENDING.clear()


atexit.register(_remove_pending)


def _fail(path: str, why: str) -> TaskError:
    return TaskError(f"{path}: cannot write: {why}", field=path)


def _umask() -> int:
    """The process umask, read without changing it where Linux allows (os.umask both sets and
    reads, which races with other threads creating files)."""
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextmanager
def _sigterm_raises() -> Iterator[None]:
    """While writing on the main thread, turn a SIGTERM that would kill the process outright into
    ``SystemExit(143)``, so the temp file is removed on the way out. A handler the program
    installed itself is left alone."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    try:
        previous = signal.getsignal(signal.SIGTERM)
    except (ValueError, OSError):  # pragma: no cover - no signals on this platform
        yield
        return
    if previous is not signal.SIG_DFL:
        yield
        return

    def _raise(signum, frame):
        raise SystemExit(SIGTERM_EXIT)

    signal.signal(signal.SIGTERM, _raise)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _open_kwargs(mode: str) -> dict:
    return {} if "b" in mode else {"encoding": "utf-8", "newline": ""}


def _write_stdout(write: Callable, mode: str) -> None:
    stream = sys.stdout.buffer if "b" in mode else sys.stdout
    write(stream)
    stream.flush()


def _write_direct(path: str, write: Callable, mode: str) -> None:
    """A FIFO, device or socket: write through it (no temp file, no rename, no fsync)."""
    try:
        f = open(path, mode, **_open_kwargs(mode))
    except OSError as exc:
        raise _fail(path, exc.strerror or str(exc)) from None
    with f:
        write(f)


def _target(path: str) -> "tuple[str, os.stat_result | None]":
    """The file a write to ``path`` lands in (symlinks followed) and its stat (None: new file)."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise _fail(path, exc.strerror or str(exc)) from None
    real = os.path.realpath(path)
    return real, st


def atomic_write(path: "str | os.PathLike[str]", write: Callable, mode: str = "w") -> None:
    """Write ``path`` with ``write(file_object)`` as the module notes describe; ``mode`` is
    ``"w"`` (UTF-8 text) or ``"wb"``. OS errors become :class:`ocqs.TaskError` naming ``path``."""
    given = os.fspath(path)
    if given == "-":
        _write_stdout(write, mode)
        return
    if given == "":
        raise _fail("''", "empty path")
    real, st = _target(given)
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise _fail(given, "is a directory")
    if st is not None and not stat.S_ISREG(st.st_mode):
        _write_direct(given, write, mode)
        return
    folder = os.path.dirname(real) or "."
    if not os.path.isdir(folder):
        raise _fail(given, f"folder {os.path.dirname(given) or folder} does not exist")
    if st is not None and (not st.st_mode & 0o222 or not os.access(real, os.W_OK)):
        # the mode bits too: root may write anything, but a 0444 file says "do not overwrite"
        raise _fail(given, "the file is read-only")
    _replace_atomically(given, real, st, write, mode)


def _replace_atomically(given: str, real: str, st, write: Callable, mode: str) -> None:
    folder = os.path.dirname(real) or "."
    name = os.path.basename(real)
    with _sigterm_raises():
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".ocqs-{name}.", suffix=".tmp", dir=folder)
        except OSError as exc:
            raise _fail(given, exc.strerror or str(exc)) from None
        with _PENDING_LOCK:
            _PENDING.add(tmp)
        try:
            with os.fdopen(fd, mode, **_open_kwargs(mode)) as f:
                write(f)
                f.flush()
                os.fsync(f.fileno())
            # mkstemp creates the file private (0600): give it the replaced file's mode and
            # owner, or what a plain open() would give a new file (0666 less the umask)
            if st is not None:
                os.chmod(tmp, stat.S_IMODE(st.st_mode))
                try:
                    os.chown(tmp, st.st_uid, st.st_gid)
                except OSError:
                    pass  # not root: the file is ours, as with any rewrite
            else:
                os.chmod(tmp, 0o666 & ~_umask())
            os.replace(tmp, real)
        except OSError as exc:
            _discard(tmp)
            raise _fail(given, exc.strerror or str(exc)) from None
        except BaseException:
            _discard(tmp)
            raise
        with _PENDING_LOCK:
            _PENDING.discard(tmp)


def _discard(tmp: str) -> None:
    try:
        os.unlink(tmp)
    except OSError:
        pass
    with _PENDING_LOCK:
        _PENDING.discard(tmp)


def atomic_write_text(path: "str | os.PathLike[str]", text: str) -> None:
    atomic_write(path, lambda f: f.write(text))
