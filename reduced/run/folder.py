"""An output folder while a run writes into it: made, held, and a failed write one line.

Every function that writes a folder (a sweep, a margin map, a diagram's or a landscape's files,
a study) does it inside :func:`writing` (or is decorated with :func:`writes`): the folder is
created, its run lock is held (:func:`reduced.run.lock.folder_lock`, so two runs never write
one folder at once; the same thread may nest it), and an ``OSError`` while writing becomes one
:class:`~reduced.errors.CannotWrite` naming the folder. This is the only place a folder's lock
is taken: the command lines take none. ``landscape compute``, whose files are written in one
go and never resumed, does not hold the lock (``hold=False``): its folder holds exactly its
files.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable, Iterator
from contextlib import contextmanager, nullcontext
from pathlib import Path
from typing import ParamSpec, TypeVar

from reduced.errors import CannotWrite
from reduced.run.lock import folder_lock

P = ParamSpec("P")
R = TypeVar("R")


@contextmanager
def writing(folder: str | Path, *, hold: bool = True) -> Iterator[Path]:
    """Hold ``folder`` (created if missing; its lock only with ``hold``) for the block that
    writes into it.

    Raises:
        FolderLocked: Another run holds it.
        CannotWrite: It cannot be made or written.
    """
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise CannotWrite(str(folder), err.strerror or str(err)) from err
    with folder_lock(folder) if hold else nullcontext(folder):
        try:
            yield folder
        except OSError as err:
            raise CannotWrite(str(folder), err.strerror or str(err)) from err


def writes(parameter: str) -> Callable[[Callable[P, R]], Callable[P, R]]:
    """Decorator: the function runs :func:`writing` its argument ``parameter`` (the folder
    it writes; its default too).

    Raises:
        TypeError: The function has no such parameter (when decorating).
    """

    def decorate(fn: Callable[P, R]) -> Callable[P, R]:
        signature = inspect.signature(fn)
        if parameter not in signature.parameters:
            raise TypeError(f"{fn.__qualname__} has no parameter {parameter!r} to write")

        @functools.wraps(fn)
        def held(*args: P.args, **kwargs: P.kwargs) -> R:
            bound = signature.bind(*args, **kwargs)
            bound.apply_defaults()
            with writing(bound.arguments[parameter]):
                return fn(*args, **kwargs)

        return held

    return decorate
