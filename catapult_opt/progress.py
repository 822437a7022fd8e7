"""A one-line progress bar on a terminal, for runs that take more than a few seconds.

Written here rather than taken from a library: a dozen lines do what is
needed (a count, a rate, a time left) and keep the dependencies to the model's.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """Progress of ``total`` items, drawn on ``stream`` only if it is a terminal.

    Parameters
    ----------
    total : int
        Items to do.
    label : str
        Shown before the bar.
    stream : file, optional
        Where to draw; standard error by default.
    delay : float
        Seconds before the bar first appears, so quick runs print nothing.
    enabled : bool, optional
        Force the bar on or off; by default on when ``stream`` is a terminal.
    unit : str
        What the items are, for the count.
    """

    def __init__(self, total: int, label: str = "sweep", stream: TextIO | None = None,
                 delay: float = 2.0, enabled: bool | None = None, unit: str = "points"):
        self.total, self.label, self.delay, self.unit = total, label, delay, unit
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = enabled if enabled is not None else bool(isatty and isatty())
        self.start = time.perf_counter()
        self.drawn = False

    def update(self, done: int, width: int = 30) -> None:
        """Redraw with ``done`` items finished (after the first ``delay`` seconds)."""
        elapsed = time.perf_counter() - self.start
        if not self.enabled or elapsed < self.delay:
            return
        fraction = done / self.total if self.total else 1.0
        fill = int(round(width * fraction))
        left = elapsed / done * (self.total - done) if done else float("nan")
        eta = f"~{left:.0f} s left" if done else "estimating"
        self.stream.write(f"\r{self.label} [{'#' * fill}{'.' * (width - fill)}] "
                          f"{done}/{self.total} {self.unit}, {elapsed:.0f} s, {eta}   ")
        self.stream.flush()
        self.drawn = True

    def close(self) -> None:
        """End the bar's line, if one was drawn."""
        if self.drawn:
            self.stream.write("\n")
            self.stream.flush()
            self.drawn = False
