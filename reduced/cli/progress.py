"""The one progress bar of every command: tqdm on stderr, silent when asked or not a terminal."""

from __future__ import annotations

import sys
from collections.abc import Callable

from tqdm import tqdm


def progress_bar(
    total: int, desc: str, quiet: bool = False, unit: str = "it", initial: int = 0
) -> tqdm:
    """A tqdm bar on stderr with rate and ETA.

    Args:
        total: Items to do (including ``initial``).
        desc: Label in front of the bar.
        quiet: No output at all (``--quiet``).
        unit: Name of one item (``trial``, ``cell``, ...).
        initial: Items already done before this run (resumed work).

    The bar is disabled when ``quiet`` is set or stderr is not a terminal, so logs and pipes
    get no carriage-return noise; updating a disabled bar costs nothing.
    """
    return tqdm(
        total=total,
        desc=desc,
        unit=unit,
        initial=initial,
        file=sys.stderr,
        disable=quiet or not sys.stderr.isatty(),
        dynamic_ncols=True,
        leave=False,
    )


def progress_callback(bar: tqdm) -> Callable[[int, int], None]:
    """A ``progress(done, total)`` callback (the library's convention) that drives ``bar``."""

    def report(done: int, total: int) -> None:
        if bar.total != total:
            bar.total = total
        bar.update(done - bar.n)

    return report
