"""Exceptions of the selfright distribution: one base class, subclasses that carry the value."""

from __future__ import annotations


class SelfRightError(Exception):
    """Base class of every error raised on purpose by selfright."""


class InvalidRobot(SelfRightError, ValueError):
    """A robot description (URDF plus joint roles) cannot be used as a serial chain.

    Attributes:
        what: The element at fault (a joint, link or file name).
        reason: Why it cannot be used.
    """

    def __init__(self, what: str, reason: str) -> None:
        self.what = what
        self.reason = reason
        super().__init__(f"{what}: {reason}")


class InvalidValue(SelfRightError, ValueError):
    """A user-supplied value (amplitude, grid, option) cannot be parsed or is out of range.

    Attributes:
        name: Name of the parameter.
        value: The rejected text or number.
        reason: Why it was rejected.
    """

    def __init__(self, name: str, value: object, reason: str) -> None:
        self.name = name
        self.value = value
        self.reason = reason
        super().__init__(f"invalid {name} {value!r}: {reason}")


SHOWN = 60  # characters of a rejected value an error message shows


def shown(value: object) -> str:
    """A rejected value as an error message shows it: its repr, cut to :data:`SHOWN`."""
    text = repr(value)
    return text if len(text) <= SHOWN else text[: SHOWN - 1] + "…"


class InvalidField(InvalidValue):
    """A field of a file or configuration does not hold what its schema allows
    (:mod:`reduced.schema`).

    Attributes:
        field: Path of the field (``legs.length``, ``attempts[1].xi``, ``line 7 P_sr``), or
            ``file`` when the file itself cannot be read (then ``value`` is its path).
        value: The value that was rejected.
        reason: What is allowed (``must be a number ≥ 0 [s]``) or what is wrong.
        source: The file it was read from (``None`` for a value given in Python).
    """

    def __init__(self, field: str, value: object, reason: str, *, source: str | None = None):
        super().__init__(field, value, reason)
        self.field = field
        self.source = source
        where = f"{source}: " if source else "invalid "
        if field == "file" and source is None:
            self.args = (f"{value}: {reason}",)
        else:
            self.args = (f"{where}{field} = {shown(value)}: {reason}",)


class InvalidMorphology(InvalidField):
    """A morphology field holds a value that is not physical or not of the right type.

    Attributes:
        field: Dotted name of the offending field (e.g. ``legs.length``).
        value: The value that was rejected.
        reason: Why it was rejected.
    """


class FolderLocked(SelfRightError):
    """Another run holds the lock of the output folder (see :mod:`reduced.run.lock`).

    Attributes:
        folder: The locked folder.
        pid: Process id of the holder (``None`` when its lock file names none yet).
        host: Host name of the holder.
        command: Command line of the holder.
    """

    def __init__(self, folder: str, pid: int | None, host: str, command: str) -> None:
        self.folder = folder
        self.pid = pid
        self.host = host
        self.command = command
        who = "another process" if pid is None else f"process {pid} on {host} ({command})"
        super().__init__(f"{folder} is in use by {who}: wait for it to end or stop it")


class CannotWrite(SelfRightError):
    """An output folder or file cannot be written (permissions, a full disk, a file in the way).

    Attributes:
        path: The folder or file.
        reason: The operating system's reason.
    """

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"cannot write to {path}: {reason}")
