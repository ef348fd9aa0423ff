"""optimize: CasADi kinematics, righting as an NLP, gait families and the optimal-gait search."""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # name → the module that defines it, imported on first use
    "Branch": "optimize.rest_branches",
    "FAMILIES": "optimize.families",
    "Family": "optimize.families",
    "FamilyGait": "optimize.families",
    "Limits": "optimize.nlp",
    "NlpSolution": "optimize.nlp",
    "Optimum": "optimize.search",
    "RestCalculus": "optimize.rest_branches",
    "Searcher": "optimize.search",
    "SolverFailure": "optimize.nlp",
    "SymbolicRobot": "optimize.symbolic",
    "Verdict": "optimize.confirm",
    "solve_righting": "optimize.nlp",
    "track": "optimize.rest_branches",
    "verdicts": "optimize.confirm",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
