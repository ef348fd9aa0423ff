"""The command-line runner every console script shares: one-line errors, exit codes, outputs.

A handler receives parsed values (the ``type=`` functions of :mod:`reduced.cli.options`), calls
the library, prints and saves. Any :class:`~reduced.errors.SelfRightError` it lets out becomes
one line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import NoReturn

from reduced.errors import SelfRightError


class UsageError(SelfRightError):
    """Bad command-line usage."""


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> NoReturn:
        """Raise instead of printing usage, so ``main`` prints one line and returns 2."""
        raise UsageError(f"{self.prog}: {message}")


def run_main(parser: argparse.ArgumentParser, argv: list[str] | None) -> int:
    """Parse ``argv`` and call ``args.func(args)``; selfright errors become one line and 2."""
    try:
        args = parser.parse_args(argv)
        return int(args.func(args) or 0)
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


def json_safe(value: object) -> object:
    """``value`` with non-finite floats replaced by ``None`` (strict JSON)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    return value
