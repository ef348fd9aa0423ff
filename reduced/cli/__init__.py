"""The command-line kit every console script shares, and ``python -m reduced`` itself."""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # name → the module that defines it, imported on first use
    "get_argument_parser": "reduced.cli.parser",
    "main": "reduced.cli.parser",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
