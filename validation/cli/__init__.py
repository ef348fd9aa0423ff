"""The ``validate`` command: parser, commands, printing (the layout of every console script)."""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # name → the module that defines it, imported on first use
    "get_argument_parser": "validation.cli.parser",
    "main": "validation.cli.parser",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
