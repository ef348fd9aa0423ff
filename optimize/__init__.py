"""optimize: CasADi kinematics, righting as an NLP, gait families and the optimal-gait search."""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # module → the public names it defines, each imported on first use
    "optimize.confirm": ("Verdict", "verdicts"),
    "optimize.families": ("FAMILIES", "Family", "FamilyGait"),
    "optimize.nlp": ("Limits", "NlpSolution", "SolverFailure", "solve_righting"),
    "optimize.optimum": ("Optimum",),
    "optimize.rest_branches": ("Branch", "RestCalculus", "track"),
    "optimize.search": ("Searcher",),
    "optimize.symbolic": ("SymbolicRobot",),
}
__all__ = sorted(name for names in _EXPORTS.values() for name in names)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
