"""The studies both sides run: named parameters, sensitivity, robustness margins."""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # module → the public names it defines, each imported on first use
    "reduced.experiment.params": ("Param", "parse_param"),
    "reduced.experiment.robustness": ("AXES", "Axis", "Margin"),
    "reduced.experiment.sensitivity": ("Sensitivity",),
}
__all__ = sorted(name for names in _EXPORTS.values() for name in names)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
