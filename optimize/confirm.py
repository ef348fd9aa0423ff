r"""What "rights in the rollout" means, and the rollout refinement of many NLP optima at once.

**Criterion.** A gait rights exactly when its cell of the predicted diagram
(:mod:`landscape.diagram`) would be in the righting class: the exact quasi-static rollout
(:func:`landscape.rollout.rollouts`) of the :class:`reduced.protocol.Protocol`'s trials of
the cell (leg, A, ξ), each perturbed as that cell's dynamic trial is, has
:math:`P_\text{sr} \ge` :data:`reduced.protocol.SUCCESS_P_SR`. A is the gait's peak amplitude
(the two-wave A itself), ξ the family's.

**Refinement.** Near the NLP optimum A_nlp the righting set in A is usually an interval, so
its lower edge is bracketed and then cut, for all problems (e.g. all ξ of the grid) in one
batched rollout per round (a round's fixed cost is large against a gait's, so few wide
rounds beat many narrow ones):

- round 0 tries A_nlp + :data:`BRACKET_STEP` × :data:`OFFSETS` (geometric upwards: on the
  smooth landscape the NLP can lie far below the exact A* at large ξ) and the ceiling (joint
  and speed limits), with A_nlp rounded to the grid of BRACKET_STEP, so that these are the
  brute-force search's own cells (same seeds);
- while nothing rights, the bracket moves up by BRACKET_STEP × :data:`MOVES`; if nothing
  rights up to the ceiling, every untried cell of that grid above the lowest amplitude tried
  is rolled out once (at the noisy upper edge of the rolling region an isolated cell can
  right: 11 cm legs, ξ = 0.7: A = 23π/48 has P_sr = 0.67, 23.5π/48 0.33, π/2 0);
- while the lowest amplitude tried rights, the bracket moves down as far (to 0);
- then each round cuts the bracket (lo non-righting, hi righting) at the cells of the
  :data:`TOLERANCE` grid inside it (all of them, or :data:`MAX_SECTIONS` − 1 evenly strided
  ones in a wider bracket) until it is at most one cell wide. Every amplitude tried but the
  ceiling is thus a cell of the brute-force search on that grid, and one cutting round
  usually suffices.

The result is hi, the smallest righting amplitude found; a problem that never rights keeps
the tried amplitude nearest A_nlp and is reported as not righting. TOLERANCE is a quarter of
the π/48 within which A* must agree with the brute-force search.

**Torque.** Under a joint torque limit, "righting" in the refinement means
:attr:`Verdict.qualifies`: the gait rights and the torque of every sampled rest state of every
trial (:func:`landscape.statics.rest_torques`, the exact model's rest states) stays within the
limit. The NLP's limit holds on its smooth inverted branch only; the rolling that follows can
need more, and small waves can need more than large ones (a slightly bowed body rests on its
middle and cantilevers both halves).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from landscape.efficiency import holding_torques
from landscape.rollout import Rollout
from landscape.trials import trial_rollouts
from reduced.gait import GaitLike
from reduced.model.robot import RobotModel
from reduced.protocol import STANDARD, SUCCESS_P_SR, Cell, Protocol, p_sr, perturbation

BRACKET_STEP = math.pi / 96  # [rad] spacing of the first round and of bracket moves
OFFSETS = (-2, -1, 0, 1, 2, 4, 8, 16, 32)  # round 0: A_nlp + BRACKET_STEP × these
MOVES = (1, 2, 4, 8, 16)  # a bracket move tries BRACKET_STEP × these beyond its end
MAX_SECTIONS = 32  # a cutting round splits the bracket into at most this many parts
TOLERANCE = math.pi / 192  # [rad] cell of the cutting grid: the bracket width at the end
MAX_ROUNDS = 12


@dataclass
class Verdict:
    """The protocol's trials of one gait.

    Attributes:
        amplitude: The amplitude A the seeds were drawn for [rad].
        seeds: Trial seeds (TRIALS,).
        runs: Their rollouts.
        p_sr: P_sr of the trials' rolls per cycle.
        torque_limit: Joint torque limits (n,) [N·m], or None.
        torque_peak: With a limit and when the gait rights: the largest |τ_j| over the rest
            states of all trials (:func:`trial_torques`) [N·m]; else None.
    """

    amplitude: float
    seeds: list[int]
    runs: list[Rollout]
    p_sr: float
    torque_limit: np.ndarray | None = None
    torque_peak: np.ndarray | None = None

    @property
    def rights(self) -> bool:
        """Whether P_sr ≥ SUCCESS_P_SR (the diagram's righting class)."""
        return self.p_sr >= SUCCESS_P_SR

    @property
    def qualifies(self) -> bool:
        """Whether it rights and, with a torque limit, holds it along every trial."""
        if not self.rights or self.torque_limit is None:
            return self.rights
        return bool(np.all(self.torque_peak <= self.torque_limit))

    @property
    def rolls_per_cycle(self) -> list[float]:
        """Signed rolls per cycle of each trial."""
        return [r.count.rolls_per_cycle for r in self.runs]

    def shown(self) -> Rollout:
        """The rollout to show: the first trial that rights, else trial 0."""
        return next((r for r in self.runs if r.rights()), self.runs[0])


def verdicts(
    model: RobotModel,
    gaits: Sequence[GaitLike],
    cells: Sequence[Cell],
    protocol: Protocol = STANDARD,
    torque_limit: np.ndarray | None = None,
) -> list[Verdict]:
    """The protocol's verdict on each gait, all trials in one :func:`rollouts` batch.

    Args:
        model: The robot.
        gaits: The gaits.
        cells: Per gait, the diagram cell whose trials it runs (A = the gait's peak
            amplitude [rad], its ξ): they give the seeds and perturbations.
        protocol: Trials, cycles, base seed and perturbation size.
        torque_limit: Joint torque limits (n,) [N·m]: the torques of righting gaits are
            checked against them (:attr:`Verdict.qualifies`); None for no limit.
    """
    seeds, runs = trial_rollouts(model, gaits, cells, protocol)
    out = []
    for gait, cell_, row, cell in zip(gaits, cells, seeds, runs, strict=True):
        rolls = [r.count.rolls_per_cycle for r in cell]
        verdict = Verdict(float(cell_.A_lat), row, cell, p_sr(rolls), torque_limit)
        if torque_limit is not None and verdict.rights:
            verdict = replace(verdict, torque_peak=trial_torques(model, gait, row, cell))
        out.append(verdict)
    return out


def trial_torques(
    model: RobotModel, gait: GaitLike, seeds: Sequence[int], runs: Sequence[Rollout]
) -> np.ndarray:
    """Largest |τ_j| [N·m] per joint over the rest states of a gait's trials.

    Trial k's shapes are the rollout's (:meth:`landscape.rollout.Rollout.shapes`: the gait's
    at ψ = ωt + φ0, its perturbation's phase offset, after a straight start's ramp); the
    torques are :func:`landscape.efficiency.holding_torques` of each sampled rest state.
    """
    peaks = [
        np.abs(holding_torques(model, gait, run, perturbation(s))[1]).max(axis=0)
        for s, run in zip(seeds, runs, strict=True)
    ]
    return np.max(peaks, axis=0)


@dataclass
class Problem:
    """One refinement: amplitudes A → gaits, started at the NLP amplitude.

    Attributes:
        start: The NLP amplitude A_nlp [rad].
        ceiling: Largest amplitude the joint and speed limits allow [rad].
        make: ``A -> (gait, amplitude, ξ)`` the gait at amplitude A and its seed parameters.
        tried: Verdicts so far, by amplitude.
        rounds: Rounds in which it had amplitudes rolled out.
        done: Whether its refinement is over.
    """

    start: float
    ceiling: float
    make: Callable[[float], tuple[GaitLike, float, float]]
    tried: dict[float, tuple[GaitLike, Verdict]] = field(default_factory=dict)
    rounds: int = 0
    done: bool = False

    def bracket(self) -> tuple[float | None, float | None]:
        """(largest non-righting amplitude below hi, smallest righting amplitude hi)."""
        amps = sorted(self.tried)
        hi = next((a for a in amps if self.tried[a][1].qualifies), None)
        below = [a for a in amps if hi is None or a < hi]
        return (below[-1] if below else None), hi

    def next_amplitudes(self) -> list[float]:
        """The amplitudes of the next round (empty when the refinement is over)."""
        if not self.tried:
            base = BRACKET_STEP * round(self.start / BRACKET_STEP)
            return self._within([base + BRACKET_STEP * k for k in OFFSETS] + [self.ceiling])
        lo, hi = self.bracket()
        if hi is None and max(self.tried) < self.ceiling:  # nothing rights yet: move up
            top = max(self.tried)
            return self._within([top + BRACKET_STEP * k for k in MOVES] + [self.ceiling])
        if hi is None:  # nothing rights up to the ceiling: fill the gaps, grid cell by cell
            grid = BRACKET_STEP * np.arange(1, math.floor(self.ceiling / BRACKET_STEP + 1e-9) + 1)
            tried = np.array(sorted(self.tried))
            near = np.abs(grid[:, None] - tried[None, :]).min(axis=1) < 0.5 * BRACKET_STEP
            return self._within([float(a) for a in grid[~near & (grid > min(tried))]])
        if lo is None:  # the lowest rights: move down
            return self._within([hi - BRACKET_STEP * k for k in MOVES])
        if hi - lo <= TOLERANCE * (1.0 + 1e-9):
            return []
        first = math.floor(lo / TOLERANCE + 1e-9) + 1  # grid cells strictly inside (lo, hi)
        inside = np.arange(first, math.ceil(hi / TOLERANCE - 1e-9))
        stride = math.ceil((len(inside) + 1) / MAX_SECTIONS)
        return self._within([TOLERANCE * float(k) for k in inside[stride - 1 :: stride]])

    def _within(self, amplitudes: list[float]) -> list[float]:
        """The untried amplitudes in (0, ceiling], each once, ascending."""
        keep = {round(min(a, self.ceiling), 12) for a in amplitudes if a > 0}
        return sorted(a for a in keep if a not in self.tried)

    def best(self) -> tuple[GaitLike, Verdict] | None:
        """The gait and verdict at the smallest righting amplitude, or None."""
        _, hi = self.bracket()
        return None if hi is None else self.tried[hi]


def refine(
    model: RobotModel,
    problems: Sequence[Problem],
    protocol: Protocol = STANDARD,
    torque_limit: np.ndarray | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> None:
    """Run the bracketing refinement of all problems, one batched rollout per round
    (a gait counts as righting when :attr:`Verdict.qualifies` under ``torque_limit``);
    ``progress(rounds done, MAX_ROUNDS)`` is called after each round."""
    for done in range(1, MAX_ROUNDS + 1):
        batch: list[tuple[Problem, float, GaitLike, float, float]] = []
        for prob in problems:
            if prob.done:
                continue
            todo = [(prob, a, *prob.make(a)) for a in prob.next_amplitudes()]
            prob.done = not todo
            batch += todo
        if not batch:
            return
        cells = [Cell.two_wave(model.leg_cm, b[3], b[4]) for b in batch]
        found = verdicts(model, [b[2] for b in batch], cells, protocol, torque_limit)
        for (prob, a, gait, _, _), verdict in zip(batch, found, strict=True):
            prob.tried[a] = (gait, verdict)
        for prob in {id(b[0]): b[0] for b in batch}.values():
            prob.rounds += 1
        if progress is not None:
            progress(done, MAX_ROUNDS)
