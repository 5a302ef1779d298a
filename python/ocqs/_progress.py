"""A progress bar on anything that takes longer than a second, silent when output is not a terminal."""

from __future__ import annotations

import sys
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
