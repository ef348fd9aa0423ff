"""The ``righting`` command: parser, commands, printing (the layout of every console script)."""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # module → the public names it defines, each imported on first use
    "righting.cli.parser": ("get_argument_parser", "main"),
}
__all__ = sorted(name for names in _EXPORTS.values() for name in names)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
