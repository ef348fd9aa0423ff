"""The one way a command's result reaches the user: one JSON object, or lines of text.

Every command returns its result as plain data (a dict of numbers, strings, lists); the runner
(:func:`reduced.cli.runner.run_main`) hands it to :func:`emit`: with ``--json`` it is printed
as one strict JSON object on one line (NaN and ±inf become ``null``, NumPy numbers plain
numbers), else the command's printer turns it into the lines a person reads.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Iterable, Mapping
from typing import Any, TextIO

from reduced.run.files import json_safe

Printer = Callable[[Mapping[str, Any]], Iterable[str]]


class Result(dict):
    """A command's result whose printer also reads facts its JSON does not carry (e.g. the
    folder a file was written to, when the JSON must equal that file): ``context``."""

    def __init__(self, data: Mapping[str, Any], **context: Any) -> None:
        super().__init__(data)
        self.context = context


def emit(
    result: Mapping[str, Any],
    *,
    as_json: bool,
    text: Printer | None = None,
    file: TextIO | None = None,
) -> None:
    """Print ``result``: one JSON object with ``as_json``, else the lines of ``text(result)``
    (nothing when the command has no printer)."""
    out = sys.stdout if file is None else file
    if as_json:
        print(json.dumps(json_safe(result), allow_nan=False), file=out)
    elif text is not None:
        for line in text(result):
            print(line, file=out)
    out.flush()
