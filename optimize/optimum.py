"""The result of the optimal-gait search: a gait, its amplitude and how it was confirmed."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from landscape.rollout import Rollout
from optimize.confirm import Verdict
from optimize.families import Family, FamilyGait
from optimize.nlp import NlpSolution


@dataclass
class Optimum:
    """An optimal gait and how it was confirmed.

    Attributes:
        gait: The gait (family and parameters).
        peak_rad: Its peak joint amplitude [rad] (the reported A*, the A of the trial
            seeds): the two-wave A, the largest amplitude of a single-sinusoid family, the
            densely sampled peak of a harmonic gait.
        nlp_peak_rad: Peak amplitude of the NLP optimum before the rollout refinement [rad].
        fold_phase_rad: Phase at which the NLP's inverted branch folds [rad].
        rights_in_rollout: Whether the protocol's trials right (P_sr ≥ SUCCESS_P_SR).
        rollout: The rollout shown (the first trial that rights, else trial 0).
        verdict: All trials of ``gait``: seeds, rollouts, P_sr.
        torque_peak_Nm: Largest |τ_j| over the rest states of all trials, per joint [N·m]
            (:func:`optimize.confirm.trial_torques`).
        torque_limit_Nm: The torque limit per joint [N·m], or None.
        nlp: The NLP solution.
        refine_rounds: Batched rollout rounds of the refinement.
        fallback: Whether a richer family fell back to the two-wave gait it contains.
        torque_bound_below: Whether the refinement's largest amplitude below A* rights but
            exceeds the torque limit.
        seconds: Wall time of its NLP plus the (shared) refinement [s].
    """

    gait: FamilyGait
    peak_rad: float
    nlp_peak_rad: float
    fold_phase_rad: float
    rights_in_rollout: bool
    rollout: Rollout
    verdict: Verdict
    torque_peak_Nm: np.ndarray  # noqa: N815
    torque_limit_Nm: np.ndarray | None  # noqa: N815
    nlp: NlpSolution
    refine_rounds: int = 0
    fallback: bool = False
    seconds: float = 0.0
    torque_bound_below: bool = False

    @property
    def family(self) -> Family:
        """The gait family."""
        return self.gait.family

    @property
    def torque_held(self) -> bool:
        """Whether the torque limit (if any) holds along every trial's rollout."""
        return self.torque_limit_Nm is None or bool(
            np.all(self.torque_peak_Nm <= self.torque_limit_Nm)
        )

    @property
    def meets_limits(self) -> bool:
        """Whether it rights in the rollout within the torque limit (if any)."""
        return self.rights_in_rollout and self.torque_held

    @property
    def torque_binds(self) -> bool:
        """Whether the torque limit set A*: the NLP's torque constraint is active (within
        1 %), or the largest amplitude below A* that the refinement tried rights but exceeds
        the limit."""
        if self.torque_limit_Nm is None:
            return False
        return self.nlp.torque_peak >= 0.99 or self.torque_bound_below
