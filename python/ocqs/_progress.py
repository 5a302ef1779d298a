"""A progress bar on anything that takes longer than a second, silent when output is not a terminal."""

from __future__ import annotations

import contextlib
import sys
import threading
import time
from typing import Iterable, Iterator, Optional, Sequence, TypeVar

T = TypeVar("T")


def progress(items: Sequence[T], desc: str = "", stream=None) -> Iterator[T]:
    """Yield ``items``; draw a bar on ``stream`` (stderr) once a second has passed, if it is a tty."""
    stream = sys.stderr if stream is None else stream
    tty = hasattr(stream, "isatty") and stream.isatty()
    n = len(items)
    start = time.monotonic()
    drawn = False
    for i, item in enumerate(items):
        yield item
        if tty and (drawn or time.monotonic() - start > 1.0):
            done = int(30 * (i + 1) / n)
            stream.write(f"\r{desc} [{'#' * done}{'.' * (30 - done)}] {i + 1}/{n}")
            stream.flush()
            drawn = True
    if drawn:
        stream.write("\n")
        stream.flush()


@contextlib.contextmanager
def elapsed(desc: str, stream=None, after: float = 1.0, every: float = 0.25) -> Iterator[None]:
    """Show ``desc… 3.2 s`` on ``stream`` (stderr, when a tty) while the block runs longer than
    ``after`` seconds; the line is cleared when it ends. For one long call (a plan), which has no
    items to count: a thread redraws the clock while the engine works with the GIL released."""
    stream = sys.stderr if stream is None else stream
    if not (hasattr(stream, "isatty") and stream.isatty()):
        yield
        return
    start = time.monotonic()
    done = threading.Event()

    def draw() -> None:
        if done.wait(after):
            return
        while not done.is_set():
            try:
                stream.write(f"\r{desc}… {time.monotonic() - start:.1f} s")
                stream.flush()
            except (OSError, ValueError):  # the terminal went away: stop drawing, keep planning
                return
            done.wait(every)
        try:
            stream.write("\r\033[K")
            stream.flush()
        except (OSError, ValueError):
            pass

    t = threading.Thread(target=draw, name="ocqs-progress", daemon=True)
    t.start()
    try:
        yield
    finally:
        done.set()
        t.join()
