"""The studies both sides run: named parameters, sensitivity, robustness margins."""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # name → the module that defines it, imported on first use
    "AXES": "reduced.experiment.robustness",
    "Axis": "reduced.experiment.robustness",
    "Margin": "reduced.experiment.robustness",
    "Param": "reduced.experiment.params",
    "Sensitivity": "reduced.experiment.sensitivity",
    "parse_param": "reduced.experiment.params",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
