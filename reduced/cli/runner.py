"""The command-line runner every console script shares: one-line errors, exit codes, outputs.

Every console script has one layout: ``<package>/cli/parser.py`` builds the argument parser,
each subcommand's ``func`` (in ``<package>/cli/commands.py``) receives parsed values (the
``type=`` functions of :mod:`reduced.cli.options`), calls the library and returns its result as
plain data, and the subcommand's ``text`` printer (``<package>/cli/printing.py``) turns that
into lines; :func:`run_main` emits it (:func:`reduced.cli.emit.emit`: ``--json`` or text). Any
:class:`~reduced.errors.SelfRightError` a command lets out becomes one line on stderr and exit
status 2. Default output folders follow one rule, ``./<tool>-<subcommand>-out``
(:func:`default_folder`).

A process that ran a command ends without the interpreter's last cyclic garbage collections
(:func:`gc.freeze` at exit): they walk every object Numba's compiler made, and took 0.28 s of
``landscape diagram``'s exit on the 2-CPU development machine (0.05 s without them). The exit
handlers still run; only objects in reference cycles are left unfinalized to the operating
system with the rest of the process (every file a command writes is closed when written).
"""

from __future__ import annotations

import argparse
import atexit
import gc
import os
import sys
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any, NoReturn

from reduced.cli.emit import emit
from reduced.errors import SelfRightError

atexit.register(gc.freeze)  # the process ends faster (module docstring)


class UsageError(SelfRightError):
    """Bad command-line usage."""


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> NoReturn:
        """Raise instead of printing usage, so ``main`` prints one line and returns 2."""
        raise UsageError(f"{self.prog}: {message}")


def command_parser(
    prog: str, description: str, *subcommands: Callable[[Any], None]
) -> argparse.ArgumentParser:
    """A console script's parser (one-line errors); each of ``subcommands`` adds its
    subcommand to the parser's subparsers (:func:`add_command`)."""
    parser = OneLineParser(prog=prog, description=description)
    if subcommands:
        sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
        for add in subcommands:
            add(sub)
    return parser


def add_command(
    sub: Any, name: str, *, summary: str, description: str, func: Callable, text: Callable | None
) -> argparse.ArgumentParser:
    """Subcommand ``name`` (``summary`` in the list, ``description`` in its ``--help``) whose
    ``func(args)`` returns the result and ``text`` prints it; its parser, for the options."""
    p = sub.add_parser(name, help=summary, description=description)
    p.set_defaults(func=func, text=text)
    return p


def run_main(parser: argparse.ArgumentParser, argv: list[str] | None) -> int:
    """Parse ``argv``, call ``args.func(args)`` and emit the result it returns (``--json`` or
    ``args.text``); selfright errors become one line and 2."""
    try:
        args = parser.parse_args(argv)
        result = args.func(args)
        if isinstance(result, Mapping):
            emit(result, as_json=getattr(args, "json", False), text=getattr(args, "text", None))
        return 0
    except SelfRightError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into e.g. `head`: stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


def output_folder(path: str | Path, option: str = "--out") -> Path:
    """An output directory that can be made: checked before any work is done, not created."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise UsageError(f"{option} {out} is not a directory")
    parent = next((p for p in [out, *out.parents] if p.exists()), Path("."))
    if not os.access(parent, os.W_OK):
        raise UsageError(f"{option} {out}: {parent} is not writable")
    return out


@contextmanager
def writing(out: Path) -> Iterator[Path]:
    """Create ``out`` and turn a failure to write into it into one usage line."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        yield out
    except OSError as err:
        raise UsageError(f"cannot write to {out}: {err.strerror or err}") from err


OLD_FOLDERS = {  # command → its default folder in 0.2 (still found for one release)
    "landscape-compute": "landscape-out",
    "landscape-diagram": "diagram-out",
    "landscape-design-chart": "design-chart-out",
    "landscape-sensitivity": "sensitivity-out",
    "landscape-robustness": "robustness-predicted",
    "validate-sweep": "simulated",
    "validate-sensitivity": "sensitivity-sim",
    "validate-robustness": "robustness",
    "optimal-gait": "optimal-gait",
}


def default_folder(given: str | None, command: str) -> Path:
    """The folder a command writes: ``--out`` as given, else ``./<command>-out`` (``command``
    is ``<tool>-<subcommand>``, e.g. ``validate-sweep``). The command's 0.2 default
    (:data:`OLD_FOLDERS`) is taken instead, with a note, for one release, when it exists and
    the new default does not."""
    if given is not None:
        return Path(given)
    new = Path(f"{command}-out")
    old = OLD_FOLDERS.get(command)
    if old is not None and not new.exists() and Path(old).is_dir():
        print(
            f"note: writing to ./{old}, the folder 0.2 wrote by default; the default is now "
            f"./{new} (rename the folder, or pass --out {old}): from 0.4 ./{old} is not found",
            file=sys.stderr,
        )
        return Path(old)
    return new
