"""The plots of ``landscape compute`` drawn by a second process, started before the computation.

Importing matplotlib and drawing the four PNGs take about as long as the computation itself;
on a machine with two or more cores a forked child imports matplotlib while this process
computes, then draws the plots while this one writes the CSV and JSON files. The child is
forked before anything is computed (nothing compiled is loaded yet, no thread started); the
report travels to it pickled through a pipe, and an error it meets comes back as one line.
Where processes cannot be forked (or on one core) the plots are drawn in this process.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from pathlib import Path
from types import TracebackType

from landscape.compute import LandscapeReport
from reduced.errors import SelfRightError


class PlotError(SelfRightError):
    """The plotting process failed."""


def _draw(conn: object) -> None:
    """The child: import the plots, wait for (report, folder), draw, send the paths back."""
    from landscape.plots import plot_all

    try:
        report, out = conn.recv()
        conn.send(("ok", [str(p) for p in plot_all(report, Path(out))]))
    except Exception as err:  # handed to the parent, which raises it as a PlotError
        conn.send(("error", f"{type(err).__name__}: {err}"))
    finally:
        conn.close()


class PlotProcess:
    """Draws :func:`landscape.plots.plot_all` in a forked child (module docstring): made
    before the computation, then :meth:`start` with its report and :meth:`wait`. A context
    manager that stops the child if the computation fails first."""

    def __init__(self) -> None:
        forkable = "fork" in mp.get_all_start_methods() and (os.cpu_count() or 1) > 1
        self._conn = self._proc = None
        self._job: tuple[LandscapeReport, Path] | None = None
        if forkable:
            ctx = mp.get_context("fork")
            self._conn, child = ctx.Pipe()
            self._proc = ctx.Process(target=_draw, args=(child,), daemon=True)
            self._proc.start()
            child.close()

    def start(self, report: LandscapeReport, out: Path) -> None:
        """Hand the report over: the child draws its plots into ``out`` from now on."""
        self._job = (report, out)
        if self._proc is not None:
            self._conn.send((report, str(out)))

    def wait(self) -> list[Path]:
        """The paths of the plots once drawn (drawn here without a child)."""
        report, out = self._job
        if self._proc is None:
            from landscape.plots import plot_all

            return plot_all(report, out)
        try:
            status, value = self._conn.recv()
        except EOFError as err:
            raise PlotError(f"the plotting process ended ({self._proc.exitcode})") from err
        finally:
            self._proc.join()
        if status != "ok":
            raise PlotError(value)
        return [Path(p) for p in value]

    def __enter__(self) -> PlotProcess:
        return self

    def __exit__(
        self, kind: type | None, error: BaseException | None, trace: TracebackType | None
    ) -> None:
        if self._proc is not None and self._proc.is_alive():
            self._proc.terminate()
            self._proc.join()
