"""PyBullet validation: dynamic trials, the simulated behaviour diagram, comparison plots."""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # module → the public names it defines, each imported on first use
    "validation.cell": ("CellResult", "run_cell", "run_cells"),
    "validation.compare": ("Agreement", "agreement", "compare"),
    "validation.health": ("Health", "assess"),
    "validation.sim": ("SimConfig", "SimulationError", "Simulator"),
    "validation.state": ("Trial",),
    "validation.store": ("TrialRow",),
    "validation.sweep": ("sweep",),
    "validation.trial_jobs": ("TrialJob", "run_job"),
}
__all__ = sorted(name for names in _EXPORTS.values() for name in names)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
