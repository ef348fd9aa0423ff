"""A one-line progress bar with rate and ETA, written to stderr."""

from __future__ import annotations

import sys
import time
from typing import TextIO

BAR_WIDTH = 28  # characters


def _clock(seconds: float) -> str:
    seconds = max(0, round(seconds))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}"


class Progress:
    """``[#####.....] done/total pct rate ETA`` redrawn in place (``\\r``) on each update.

    Args:
        total: Number of items to do in this run.
        label: Prefix of the line.
        stream: Where to write (stderr by default); ``None`` disables output.
        skipped: Items already done before this run (shown, not timed).
    """

    def __init__(
        self,
        total: int,
        label: str = "trials",
        stream: TextIO | None = sys.stderr,
        skipped: int = 0,
    ) -> None:
        self.total, self.label, self.stream, self.skipped = total, label, stream, skipped
        self.done = 0
        self.start = time.perf_counter()
        self._draw()

    def update(self, n: int = 1) -> None:
        """Count ``n`` more finished items and redraw."""
        self.done += n
        self._draw()

    def line(self) -> str:
        """The current progress line (without ``\\r``)."""
        elapsed = time.perf_counter() - self.start
        frac = self.done / self.total if self.total else 1.0
        filled = round(BAR_WIDTH * frac)
        rate = self.done / elapsed if elapsed > 0 and self.done else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else float("nan")
        eta_text = _clock(eta) if rate > 0 else "?"
        extra = f" (+{self.skipped} already done)" if self.skipped else ""
        return (
            f"{self.label} [{'#' * filled}{'.' * (BAR_WIDTH - filled)}] {self.done}/{self.total}"
            f" {100 * frac:5.1f}% {rate * 60:6.1f}/min elapsed {_clock(elapsed)} ETA {eta_text}"
            f"{extra}"
        )

    def _draw(self) -> None:
        if self.stream is None:
            return
        self.stream.write("\r" + self.line())
        self.stream.flush()

    def close(self) -> None:
        """End the line."""
        if self.stream is not None:
            self.stream.write("\n")
            self.stream.flush()
