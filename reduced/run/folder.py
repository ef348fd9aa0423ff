"""An output folder while a run writes into it: made, held, and a failed write one line.

Every function that writes a folder (a sweep, a margin map, a diagram's or a landscape's files,
a study) does it inside :func:`writing`: the folder is created, its run lock is held
(:func:`reduced.run.lock.folder_lock`, so two runs never write one folder at once; the same
thread may nest it), and an ``OSError`` while writing becomes one
:class:`~reduced.errors.CannotWrite` naming the folder. This is the only place a folder's lock
is taken: the command lines take none. ``landscape compute``, whose files are written in one
go and never resumed, does not hold the lock (``hold=False``): its folder holds exactly its
files.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager, nullcontext
from pathlib import Path

from reduced.errors import CannotWrite
from reduced.run.lock import folder_lock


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
