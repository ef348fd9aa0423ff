"""optimize: CasADi kinematics, righting as an NLP, gait families and the optimal-gait search."""

from optimize.confirm import Verdict, verdicts
from optimize.families import FAMILIES, Family, FamilyGait
from optimize.nlp import Limits, NlpSolution, SolverFailure, solve_righting
from optimize.rest_branches import Branch, RestCalculus, track
from optimize.search import Optimum, Searcher
from optimize.symbolic import SymbolicRobot

__all__ = [
    "FAMILIES",
    "Branch",
    "Family",
    "FamilyGait",
    "Limits",
    "NlpSolution",
    "Optimum",
    "RestCalculus",
    "Searcher",
    "SolverFailure",
    "SymbolicRobot",
    "Verdict",
    "solve_righting",
    "track",
    "verdicts",
]
