"""The run lock of an output folder: held across processes, named, never left behind."""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import socket
import subprocess
import sys
import threading
from multiprocessing.synchronize import Event
from pathlib import Path

import pytest

from reduced.errors import FolderLocked, InvalidValue
from reduced.run.lock import LOCK, folder_lock

ROOT = str(Path(__file__).resolve().parents[3])  # holds reduced/, for the helper processes
TRY = """
import sys
from reduced.errors import FolderLocked
from reduced.run.lock import folder_lock
try:
    with folder_lock(sys.argv[1]):
        print("took it")
except FolderLocked as err:
    print(err.pid)
"""


def _other_process_tries(folder: Path) -> str:
    """What another process gets on ``folder``: "took it" or the holder's pid."""
    env = {**os.environ, "PYTHONPATH": ROOT}
    argv = [sys.executable, "-c", TRY, str(folder)]
    done = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=60, check=True)
    return done.stdout.strip()


def test_second_process_is_refused_with_the_holders_name(holder, tmp_path: Path) -> None:
    """While another process holds the folder, taking it raises FolderLocked naming that
    process (pid, host, command line) and the folder, in one line."""
    out = tmp_path / "out"
    with pytest.raises(FolderLocked) as caught, folder_lock(out):
        pass
    err = caught.value
    assert (err.pid, err.host, err.folder) == (holder.pid, socket.gethostname(), str(out))
    assert err.command.startswith("python -c")
    assert str(out) in str(err) and str(holder.pid) in str(err) and "\n" not in str(err)


def test_lock_is_free_again_after_the_holder_ends(holder, tmp_path: Path) -> None:
    """When the holder leaves its block, the lock file is emptied and the folder is free."""
    holder.communicate("\n", timeout=30)
    assert (tmp_path / "out" / LOCK).read_text() == ""
    with folder_lock(tmp_path / "out"):
        info = json.loads((tmp_path / "out" / LOCK).read_text())
    assert info["pid"] == os.getpid()


def test_lock_of_a_killed_process_is_taken_over(holder, tmp_path: Path) -> None:
    """A holder killed by SIGKILL leaves its name in the file but no lock: the next run takes
    the folder and writes its own name."""
    holder.send_signal(signal.SIGKILL)
    holder.wait(timeout=30)
    assert json.loads((tmp_path / "out" / LOCK).read_text())["pid"] == holder.pid
    with folder_lock(tmp_path / "out"):
        assert json.loads((tmp_path / "out" / LOCK).read_text())["pid"] == os.getpid()


def test_leftover_lock_file_with_a_dead_pid_does_not_block(tmp_path: Path) -> None:
    """A lock file that names a process that no longer exists does not stop a run."""
    code = "import os; print(os.getpid())"
    dead = subprocess.run([sys.executable, "-c", code], text=True, capture_output=True, check=True)
    (tmp_path / LOCK).write_text(json.dumps({"pid": int(dead.stdout), "host": "h", "command": "c"}))
    with folder_lock(tmp_path):
        assert _other_process_tries(tmp_path) == str(os.getpid())


def _wait(event: Event) -> None:
    event.wait(60)


def test_forked_worker_does_not_keep_the_lock(tmp_path: Path) -> None:
    """A worker forked while the folder is locked does not hold it after its parent lets go."""
    context = multiprocessing.get_context("fork")
    event = context.Event()
    with folder_lock(tmp_path):
        worker = context.Process(target=_wait, args=(event,))
        worker.start()
    try:
        assert worker.is_alive()
        assert _other_process_tries(tmp_path) == "took it"
    finally:
        event.set()
        worker.join(60)


def test_same_thread_reenters_other_thread_is_refused(tmp_path: Path) -> None:
    """The holding thread may lock the folder again inside its block; another thread of the
    same process may not, and the outer block still holds the lock after the inner one."""
    refused: list[FolderLocked] = []

    def other() -> None:
        try:
            with folder_lock(tmp_path):
                pass
        except FolderLocked as err:
            refused.append(err)

    with folder_lock(tmp_path):
        with folder_lock(tmp_path):
            pass
        thread = threading.Thread(target=other)
        thread.start()
        thread.join(60)
        assert _other_process_tries(tmp_path) == str(os.getpid())
    assert [err.pid for err in refused] == [os.getpid()]


def test_folder_that_is_a_file_is_refused(tmp_path: Path) -> None:
    """A path that is a file cannot be locked: InvalidValue naming it."""
    path = tmp_path / "file"
    path.write_text("x")
    with pytest.raises(InvalidValue, match="file"), folder_lock(path):
        pass


def test_a_writer_holds_its_folder_argument(tmp_path: Path) -> None:
    """A function decorated with reduced.run.folder.writes runs with its folder argument held
    (also when the argument is its default), and a parameter it lacks is refused when
    decorating."""
    from reduced.run.folder import writes

    @writes("out")
    def write(x: int, out: Path = tmp_path / "default") -> str:
        return json.loads((Path(out) / LOCK).read_text())["command"]

    assert write(1, out=tmp_path / "given") and write(2)
    assert (tmp_path / "default" / LOCK).exists()
    with pytest.raises(TypeError, match="folder"):
        writes("folder")(write)
