"""Plots drawn by forked processes, started before the computation whose result they show.

Importing matplotlib and drawing the plots take about as long as the computation itself. A
:class:`PlotProcess` is made before anything is computed: it forks a child that imports the
plotting module (and with it matplotlib) while this process computes. Handed the result
(:meth:`PlotProcess.start`), the child asks the module's ``plot_tasks`` for the plots to draw
and draws them, every CPU this process may use drawing a share (the child forks one helper per
further CPU, up to one per plot), while this process writes its other files. The result
travels pickled through a pipe, an error comes back as one line. Where processes cannot be
forked, or on one CPU, the plots are drawn in this process, one after the other.

A plotting module (:mod:`landscape.plots`, :mod:`landscape.diagram_plots`) defines
``plot_tasks(*args)``: the plots of one result, each a callable without arguments that draws
one plot (or a few) and returns its path (or their paths).

Measured on the shared 2-CPU development machine (medians of 5, in a process that has
imported matplotlib): the four plots of ``landscape compute --leg 11`` take 0.70 s one after
the other and 0.47 s two by two, the two heatmaps of ``landscape diagram --leg 0 --leg 11``
0.52 s and 0.31 s; the child's import of matplotlib (0.45 s) ends before the computation does.
"""

from __future__ import annotations

import importlib
import multiprocessing as mp
import signal
from collections.abc import Callable, Sequence
from pathlib import Path
from types import TracebackType
from typing import Any

from reduced.errors import SelfRightError
from reduced.run.engine import cpu_count

PlotTask = Callable[[], Path | list[Path]]


class PlotError(SelfRightError):
    """The plotting process failed."""


def _paths(drawn: Path | list[Path]) -> list[str]:
    """The paths one task returned, as strings."""
    return [str(p) for p in (drawn if isinstance(drawn, list) else [drawn])]


def draw(module: str, *args: Any) -> list[Path]:
    """Draw the plots of ``module``'s ``plot_tasks(*args)`` here, one after the other; their
    paths in task order."""
    plots = importlib.import_module(module)
    return [Path(p) for task in plots.plot_tasks(*args) for p in _paths(task())]


def _reply(conn: Any, reply: tuple[str, Any] | None) -> None:
    """Send ``reply`` (if any) up the pipe and close it; a process whose parent is gone (stopped
    by an interrupt) has nobody to tell."""
    try:
        if reply is not None:
            conn.send(reply)
    except BrokenPipeError:
        pass
    finally:
        conn.close()


def _helper(tasks: Sequence[PlotTask], conn: Any) -> None:
    """A helper of the child: draw ``tasks`` and send their paths (or the error) back."""
    try:
        reply = ("ok", [_paths(task()) for task in tasks])
    except Exception as err:  # handed to the child, which hands it on
        reply = ("error", f"{type(err).__name__}: {err}")
    _reply(conn, reply)


def _draw_shared(tasks: Sequence[PlotTask]) -> list[str]:
    """Draw ``tasks``, this process and one forked helper per further CPU taking every n-th;
    the paths in task order."""
    n = min(len(tasks), cpu_count())
    ctx = mp.get_context("fork")
    helpers = []
    for k in range(1, n):
        receive, send = ctx.Pipe(duplex=False)
        proc = ctx.Process(target=_helper, args=(tasks[k::n], send))
        proc.start()
        send.close()
        helpers.append((proc, receive))
    shares = [[_paths(task()) for task in tasks[::n]]]
    for proc, receive in helpers:
        try:
            status, value = receive.recv()
        except EOFError:
            status, value = "error", f"a plotting helper ended ({proc.exitcode})"
        finally:
            proc.join()
        if status != "ok":
            raise PlotError(value)
        shares.append(value)
    drawn: list[list[str]] = [[] for _ in tasks]
    for k, share in enumerate(shares):
        drawn[k::n] = share
    return [path for paths in drawn for path in paths]


def _child(conn: Any, parent_end: Any, module: str) -> None:
    """The child: import the plotting module, wait for its arguments, draw, send the paths."""
    # an interrupt (Ctrl-C reaches the whole process group) is the parent's to handle: it
    # stops this child; the helpers forked from here inherit the same
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent_end.close()  # so that the parent's end closing is the end of the pipe here
    try:
        plots = importlib.import_module(module)
        args = conn.recv()
        reply = ("ok", _draw_shared(plots.plot_tasks(*args)))
    except EOFError:  # the parent ended without a result to draw
        reply = None
    except Exception as err:  # handed to the parent, which raises it as a PlotError
        reply = ("error", f"{type(err).__name__}: {err}")
    _reply(conn, reply)


class PlotProcess:
    """Draws the plots of a plotting module in forked processes (module docstring): made
    before the computation, then :meth:`start` with the result and :meth:`wait` for the
    paths. A context manager that stops the child if the computation fails first.

    Args:
        module: The plotting module (``plot_tasks``); ``landscape compute``'s by default.
    """

    def __init__(self, module: str = "landscape.plots") -> None:
        self._module = module
        self._conn = self._proc = None
        self._args: tuple[Any, ...] | None = None
        if "fork" in mp.get_all_start_methods() and cpu_count() > 1:
            ctx = mp.get_context("fork")
            self._conn, child = ctx.Pipe()
            # not a daemon: it forks the helpers that draw beside it
            self._proc = ctx.Process(target=_child, args=(child, self._conn, module))
            self._proc.start()
            child.close()

    def start(self, *args: Any) -> None:
        """Hand the result over: the plots of ``plot_tasks(*args)`` are drawn from now on."""
        self._args = args
        if self._proc is not None:
            self._conn.send(args)

    def wait(self) -> list[Path]:
        """The paths of the plots once drawn, in ``plot_tasks`` order (drawn here without a
        child)."""
        if self._proc is None:
            return draw(self._module, *self._args)
        try:
            status, value = self._conn.recv()
        except EOFError as err:
            self._proc.join()
            raise PlotError(f"the plotting process ended ({self._proc.exitcode})") from err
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
