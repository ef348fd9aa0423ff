"""One run at a time per output folder: an exclusive lock on ``DIR/.lock`` for the whole run.

A run that writes a folder holds :func:`folder_lock` while it writes, through
:func:`reduced.run.folder.writing` (the one place it is taken). The lock is an
``fcntl.flock`` on ``DIR/.lock``, taken without waiting; the holder writes its pid, host and
command line into the file (and empties it when done) so that a second run can name it in
:class:`~reduced.errors.FolderLocked`.

The kernel drops a ``flock`` when its holder's last descriptor closes, so a run that was
killed (even by SIGKILL) leaves no lock behind: the next run finds the file unlocked and takes
it over, whatever pid the file still names. Worker processes forked while the lock is held
close their copy of the descriptor, so an orphaned worker never keeps a folder locked. The
same thread may re-enter the lock of a folder it holds (a command locking the folder around a
library call that locks it too); another thread or process may not.
"""

from __future__ import annotations

import fcntl
import json
import os
import shlex
import socket
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import ParamSpec, TypeVar

from reduced.errors import FolderLocked, InvalidValue

LOCK = ".lock"  # the lock file's name inside the folder

P = ParamSpec("P")
R = TypeVar("R")


@dataclass
class _Hold:
    """A lock this process holds: its descriptor and the thread that took it."""

    fd: int
    thread: int


_HELD: dict[Path, _Hold] = {}  # folder (resolved) → this process's hold on it


def _forget_in_child() -> None:
    """In a forked child: close the inherited lock descriptors (the parent keeps its locks)."""
    for hold in _HELD.values():
        os.close(hold.fd)
    _HELD.clear()


os.register_at_fork(after_in_child=_forget_in_child)


def _command() -> str:
    """This process's command line, one line: the program's name (``python -m pkg`` for a
    package's __main__, ``python -c`` for a command) and its arguments."""
    argv = list(sys.argv) or [sys.executable]
    first = Path(argv[0])
    if first.name == "__main__.py":
        argv[0] = f"python -m {first.parent.name}"
    else:
        argv[0] = "python -c" if argv[0] == "-c" else first.name
    return " ".join([argv[0], shlex.join(argv[1:])]).strip().replace("\n", " ")


def _holder(path: Path) -> tuple[int | None, str, str]:
    """(pid, host, command) written in a lock file; ``(None, "", "")`` when unreadable."""
    try:
        info = json.loads(path.read_text())
        return int(info["pid"]), str(info["host"]), str(info["command"])
    except (OSError, ValueError, KeyError, TypeError):
        return None, "", ""


@contextmanager
def folder_lock(folder: Path) -> Iterator[Path]:
    """Hold the run lock of ``folder`` (created if missing) until the block ends.

    Args:
        folder: The output folder.

    Yields:
        The folder.

    Raises:
        FolderLocked: Another process (or another thread of this one) holds the lock.
        InvalidValue: The folder or its lock file cannot be created, opened or locked.
    """
    folder = Path(folder)
    key = folder.resolve()
    hold = _HELD.get(key)
    if hold is not None and hold.thread == threading.get_ident():
        yield folder  # re-entered: the outer block releases
        return
    path = folder / LOCK
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as err:
        raise InvalidValue("output folder", str(folder), err.strerror or str(err)) from err
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError as err:
        os.close(fd)
        raise FolderLocked(str(folder), *_holder(path)) from err
    except OSError as err:  # a file system without locks
        os.close(fd)
        reason = f"cannot be locked ({err.strerror or err})"
        raise InvalidValue("output folder", str(folder), reason) from err
    info = {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "command": _command(),
        "started_unix": time.time(),
    }
    os.ftruncate(fd, 0)
    os.pwrite(fd, (json.dumps(info) + "\n").encode(), 0)
    _HELD[key] = _Hold(fd, threading.get_ident())
    try:
        yield folder
    finally:
        del _HELD[key]
        os.ftruncate(fd, 0)  # before unlocking: a run refused later never reads a stale name
        os.close(fd)
