r"""The optimal-gait search: NLP optima re-checked, and refined, by the exact rollout.

For the two-wave family at one ξ the search (1) finds starting points with a smooth rollout
(:func:`optimize.rest_branches.track`, with falls) from the inverted state on an amplitude grid, in
ascending batches, keeping the smallest amplitude at which the body leaves the inverted
capture band (a gait is tracked only until it has left it; see :meth:`Searcher._scan`), (2)
solves the righting NLP (:func:`optimize.nlp.solve_righting`) from it, and (3) moves its
amplitudes to the lower edge of the righting interval by the protocol's trials
(:mod:`optimize.confirm`): "rights in the rollout" means P_sr ≥ SUCCESS_P_SR over the seeded
trials, exactly as in the predicted diagram. Over a grid of ξ the NLPs run one after the
other and all refinements together. Under a torque limit the scan prefers gaits whose smooth
inverted branch holds it, and the refinement's gaits must hold it along every trial
(:attr:`optimize.confirm.Verdict.qualifies`). When IPOPT fails at a ξ, the refinement starts
from the scan's start instead (under a limit only if that start holds it), or, without a
limit, from the amplitude limit when no scanned gait leaves the inverted state on the smooth
landscape (``nlp.status`` says which; the fold phase is then NaN). Each ξ's NLP starts
from its own scan, not from the neighbouring ξ's optimum.

A richer family starts from the best two-wave gait it contains and falls back to it whenever
its own optimum is not better or does not right in the rollout (within the torque limit), so
it is never worse.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from landscape.rollout import Rollout
from optimize.confirm import Problem, Verdict, refine, trial_torques, verdicts
from optimize.families import Family, FamilyGait
from optimize.nlp import FOLD_ROLL, Limits, NlpSolution, SolverFailure, solve_righting
from optimize.rest_branches import Branch, RestCalculus, track
from optimize.symbolic import SymbolicRobot
from reduced.gait import DEFAULT_PERIOD
from reduced.model.robot import RobotModel
from reduced.protocol import GRID_XIS, Cell, Protocol

SCAN_AMPLITUDES = math.pi / 48 * np.arange(1, 25)  # [rad] starting-point grid
SCAN_PHASES = 97  # phase samples of the starting-point tracker over one cycle
SCAN_STRIDE = 2  # beyond its first batch the scan tracks every SCAN_STRIDE-th amplitude
SCAN_BATCH = 3  # amplitudes per family tracked together
A_MAX = math.pi / 2  # [rad] largest amplitude searched
FREE_START_MARGIN = 0.05  # relative amplitude margin of a richer family's starting gait
TORQUE_FRACTION = 1.0  # default torque limit as a fraction of stall (the servo's stall torque)
BAND = (math.pi, FOLD_ROLL)  # [rad] the inverted capture band a start must leave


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


class Searcher:
    """The search for one robot: its CasADi functions are built once and reused.

    Args:
        model: The robot.
        torque_fraction: Torque limit as a fraction of stall; ``None`` for no limit.
        period: Gait period T [s].
        seed: Base seed of the protocol's trials (:func:`reduced.protocol.trial_seed`).
        progress: ``progress(stage, done, total)`` after each scan batch (``"scan"``), NLP
            (``"NLP"``, one per ξ of a grid) and refinement round (``"refinement"``, total
            :data:`optimize.confirm.MAX_ROUNDS`, an upper bound); None for silence.
        conventions: Gait conventions of the families (``index_from``, ``phase_index``,
            ``vertical_sign``; reduced.gait), default the documented defaults.
    """

    def __init__(
        self,
        model: RobotModel,
        torque_fraction: float | None = TORQUE_FRACTION,
        period: float = DEFAULT_PERIOD,
        seed: int = 0,
        progress: Callable[[str, int, int], None] | None = None,
        conventions: dict[str, str | int] | None = None,
    ) -> None:
        self.model, self.seed = model, int(seed)
        self.conventions = dict(conventions or {})
        self.progress = progress
        self.calc = RestCalculus(SymbolicRobot(model))
        torque = None if torque_fraction is None else torque_fraction * model.effort_limit
        self.limits = Limits(
            model.joint_lower, model.joint_upper, model.velocity_limit, torque, period
        )
        self.a_max = float(min(A_MAX, np.min(model.joint_upper), -np.max(model.joint_lower)))
        self._solvers: dict = {}  # built righting NLPs, reused across ξ and starts

    def _scan(self, families: list[Family]) -> list[tuple[list[tuple[float, Branch, bool]], bool]]:
        """Per family, the smallest scanned amplitude found whose smooth rollout from the
        inverted state leaves its capture band (:meth:`optimize.rest_branches.Branch.exit_segment`)
        and whose inverted branch holds the torque limit, as ([(amplitude, exit piece, exit flag)],
        True); when no leaving gait holds it, the smallest leaving one and False; ([], True) if
        none leaves.

        The first :data:`SCAN_BATCH` amplitudes are tracked, then every :data:`SCAN_STRIDE`-th,
        in ascending batches of SCAN_BATCH for all families still without a start in one
        :func:`optimize.rest_branches.track` call; then, in one more call for all families, the
        amplitude skipped below a family's first leaving one. This finds the smallest leaving
        amplitude of the full grid unless a skipped one leaves while the next tracked one stays.
        """
        amps = SCAN_AMPLITUDES[self.a_max >= SCAN_AMPLITUDES]
        head = np.arange(min(SCAN_BATCH, len(amps)))
        tail = np.arange(len(amps) - 1, len(head) - 1, -SCAN_STRIDE)[::-1]  # ends at a_max
        batches = [head] + [tail[lo : lo + SCAN_BATCH] for lo in range(0, len(tail), SCAN_BATCH)]
        found: list[tuple[int, Branch, bool] | None] = [None] * len(families)
        leaving: list[tuple[int, Branch, bool] | None] = [None] * len(families)

        def first(i: int, exits: list, held: bool = True) -> tuple[int, Branch, bool] | None:
            """The first exit of family i (that holds the torque limit, if ``held``)."""
            return next(
                (
                    e
                    for e in exits
                    if e is not None
                    and (not held or self._holds_torque(families[i], amps[e[0]], e[1]))
                ),
                None,
            )

        for done, batch in enumerate(batches, 1):
            todo = [i for i, f in enumerate(found) if f is None]
            if not todo:
                break
            tracked = self._exits(families, amps, todo, [batch] * len(todo))
            for i, exits in zip(todo, tracked, strict=True):
                leaving[i] = leaving[i] or first(i, exits, held=False)
                found[i] = first(i, exits)
            self._report("scan", done, len(batches))
        skipped = {  # untracked amplitudes between the last tracked one and the first leaving
            i: np.arange(max(f[0] - SCAN_STRIDE + 1, len(head)), f[0])
            for i, f in enumerate(found)
            if f is not None
        }
        below = [i for i, k in skipped.items() if len(k)]
        if below:
            finer = [skipped[i] for i in below]
            for i, exits in zip(below, self._exits(families, amps, below, finer), strict=True):
                found[i] = first(i, exits) or found[i]
        out = []
        for f, g in zip(found, leaving, strict=True):
            start, held = (f, True) if f is not None else (g, g is None)
            out.append(([] if start is None else [(float(amps[start[0]]), *start[1:])], held))
        return out

    def _report(self, stage: str, done: int, total: int) -> None:
        if self.progress is not None:
            self.progress(stage, done, total)

    def _exits(
        self, families: list[Family], amps: np.ndarray, todo: list[int], rows: list[np.ndarray]
    ) -> list[list[tuple[int, Branch, bool] | None]]:
        """Per family ``todo[j]`` and amplitude index k in ``rows[j]``, all tracked in one
        call: (k, exit piece, exit flag), or None where the gait stays in the capture band."""
        thetas = [
            np.array([families[i].from_two_wave(a) for a in amps[r]])
            for i, r in zip(todo, rows, strict=True)
        ]

        def angles(phi: np.ndarray) -> np.ndarray:
            return np.concatenate(
                [families[i].angles_batch(t, phi) for i, t in zip(todo, thetas, strict=True)]
            )

        phases = np.linspace(0.0, 2 * math.pi, SCAN_PHASES)
        branches = iter(
            track(self.model, angles, phases, np.array([math.pi, 0.0]), self.calc.beta, BAND)
        )
        out = []
        for r in rows:
            exits = []
            for k in r:
                exit_ = next(branches).exit_segment(math.pi, FOLD_ROLL)
                exits.append(None if exit_ is None else (int(k), *exit_))
            out.append(exits)
        return out

    def _holds_torque(self, family: Family, amplitude: float, piece: Branch) -> bool:
        """Whether the smooth inverted branch ``piece`` of the family's two-wave gait of
        ``amplitude`` [rad] stays within the torque limit (True without one)."""
        if self.limits.torque is None:
            return True
        q = family.angles_batch(family.from_two_wave(amplitude), piece.phases)[0]
        tau = np.array(self.calc.torques.map(len(q))(q.T, piece.z.T))
        return bool(np.all(np.abs(tau) <= self.limits.torque[:, None]))

    def _solve(self, family: Family, starts: list[tuple[np.ndarray, Branch, bool]]) -> NlpSolution:
        best, failure = None, None
        for theta0, branch, exit_ in starts:
            try:
                sol = solve_righting(
                    self.calc,
                    family,
                    theta0,
                    [branch],
                    self.limits,
                    self.a_max,
                    (math.pi,),
                    (exit_,),
                    cache=self._solvers,
                )
            except SolverFailure as err:
                failure = err
                continue
            if best is None or sol.peak < best.peak:
                best = sol
        if best is None:
            if failure is None:
                raise SolverFailure(
                    "no start: no scanned gait leaves the inverted state",
                    f"the {family.name} family",
                )
            raise failure
        return best

    def _nlp(
        self, family: Family, scan: tuple[list[tuple[float, Branch, bool]], bool]
    ) -> tuple[Family, NlpSolution]:
        """The two-wave righting NLP of ``family`` from the scan's starts (and whether they
        hold the torque limit: only then may the first stand in when IPOPT fails)."""
        starts, held = scan
        try:
            sol = self._solve(family, [(family.from_two_wave(a), b, e) for a, b, e in starts])
        except SolverFailure as err:
            if self.limits.torque is not None and not (starts and held):
                raise
            if not starts:  # the smooth landscape never folds: search down from the limit
                return family, _limit_solution(self.a_max, err.status)
            sol = _scan_solution(starts[0], err.status)  # the rollout climbs from there
        return family, sol

    def two_wave(self, xi: float) -> Optimum:
        """A*(ξ): the minimal righting two-wave amplitude at ``xi``, confirmed by rollout."""
        t0 = time.perf_counter()
        family = Family("two-wave", self.model.roles, float(xi), **self.conventions)
        family, sol = self._nlp(family, self._scan([family])[0])
        self._report("NLP", 1, 1)
        return self._confirm([(family, sol, time.perf_counter() - t0)])[0]

    def free_form(self, name: str, base: Optimum) -> Optimum:
        """The optimum of family ``name`` started from (and never worse than) ``base``.

        ``base`` may come from a search without torque limit (a start only); the fallback to
        it is then not allowed when this search has one, and failure raises.
        """
        t0 = time.perf_counter()
        xi = base.family.xi
        family = Family(name, self.model.roles, xi, **self.conventions)
        embedded = family.from_two_wave(base.peak_rad, xi)
        fallback = replace(base, gait=FamilyGait(family, tuple(embedded), base.gait.period))
        fallback.fallback = True
        may_fall_back = self.limits.torque is None or base.torque_limit_Nm is not None
        # start off the two-wave fold (a degenerate point for IPOPT): a slightly larger gait
        theta0 = family.from_two_wave(base.peak_rad * (1.0 + FREE_START_MARGIN), xi)
        phases = np.linspace(0.0, 2 * math.pi, SCAN_PHASES)
        (path,) = track(
            self.model,
            lambda phi: family.angles_batch(theta0, phi),
            phases,
            np.array([math.pi, 0.0]),
            self.calc.beta,
            BAND,
        )
        start = path.exit_segment(math.pi, FOLD_ROLL)
        if start is None and len(base.nlp.branches[0]):
            start = _as_branch(base.nlp)
        try:
            if start is None:
                raise SolverFailure(
                    "no start: the starting gait does not leave the inverted state",
                    f"the {name} family",
                )
            sol = self._solve(family, [(theta0, *start)])
        except SolverFailure:
            if may_fall_back:
                return fallback
            raise
        self._report("NLP", 1, 1)
        found = self._confirm([(family, sol, time.perf_counter() - t0)])[0]
        better = found.meets_limits and found.peak_rad <= base.peak_rad
        if better or not may_fall_back:
            return found
        fallback.seconds = time.perf_counter() - t0
        return fallback

    def best_two_wave(self, xis: np.ndarray = GRID_XIS) -> tuple[Optimum, list[Optimum | None]]:
        """A*(ξ) over ``xis`` (None where IPOPT fails) and the best righting one.

        The scans run together, the NLPs one ξ after the other, the refinements together.
        """
        t0 = time.perf_counter()
        families = [
            Family("two-wave", self.model.roles, float(xi), **self.conventions) for xi in xis
        ]
        scans = self._scan(families)
        scan_share = (time.perf_counter() - t0) / max(len(families), 1)
        solved = []
        for family, starts in zip(families, scans, strict=True):
            t0 = time.perf_counter() - scan_share
            try:
                family, sol = self._nlp(family, starts)
            except SolverFailure as err:
                solved.append(None)
                failure = err
            else:
                solved.append((family, sol, time.perf_counter() - t0))
            self._report("NLP", len(solved), len(families))
        if all(x is None for x in solved) and solved:
            raise SolverFailure(f"{failure.status} at every ξ", "the two-wave family")
        found = iter(self._confirm([s for s in solved if s is not None]))
        curve = [None if s is None else next(found) for s in solved]
        righting = [o for o in curve if o is not None and o.meets_limits]
        if not righting:
            raise SolverFailure("no two-wave gait rights in the rollout", "the grid of ξ")
        return min(righting, key=lambda o: o.peak_rad), curve

    def _confirm(self, solved: list[tuple[Family, NlpSolution, float]]) -> list[Optimum]:
        """Refine NLP optima (family, solution, NLP seconds) together by the protocol's
        trials (:func:`optimize.confirm.refine`) into optima."""
        t0 = time.perf_counter()
        speed = float(self.limits.speed.min())
        problems = []
        for family, sol, _ in solved:
            peak = max(family.peak(sol.theta), 1e-9)

            def make(a: float, family: Family = family, sol: NlpSolution = sol, peak: float = peak):
                theta = family.scaled(sol.theta, a / peak)
                gait = FamilyGait(family, tuple(float(x) for x in theta), self.limits.period)
                exact = a if family.single_sinusoid else gait.peak_amplitude()
                return gait, exact, _seed_xi(gait)

            ceiling = min(self.a_max, peak * speed / make(peak)[0].peak_speed())
            problems.append(Problem(peak, ceiling, make))
        rounds = None if self.progress is None else lambda d, t: self._report("refinement", d, t)
        refine(self.model, problems, Protocol(seed=self.seed), self.limits.torque, rounds)
        shared = time.perf_counter() - t0
        out = []
        for (_, sol, nlp_seconds), prob in zip(solved, problems, strict=True):
            best = prob.best()
            if best is None:  # nothing rights: report the NLP gait and its verdict
                a = min(prob.tried, key=lambda x: abs(x - prob.start), default=None)
                best = prob.tried[a] if a is not None else _lone(self, prob)
            gait, verdict = best
            run = verdict.shown()
            torques = verdict.torque_peak
            if torques is None:
                torques = trial_torques(self.model, gait, verdict.seeds, verdict.runs)
            out.append(
                Optimum(
                    gait=gait,
                    peak_rad=verdict.amplitude,
                    nlp_peak_rad=sol.peak,
                    fold_phase_rad=sol.fold_phases[0],
                    rights_in_rollout=verdict.rights,
                    rollout=run,
                    verdict=verdict,
                    torque_peak_Nm=torques,
                    torque_limit_Nm=self.limits.torque,
                    nlp=sol,
                    refine_rounds=prob.rounds,
                    torque_bound_below=_bound_below(prob),
                    seconds=nlp_seconds + shared,
                )
            )
        return out


def _bound_below(prob: Problem) -> bool:
    """Whether the bracket's lower end rights in the rollout but fails the torque limit."""
    lo, hi = prob.bracket()
    return hi is not None and lo is not None and prob.tried[lo][1].rights


def _seed_xi(gait: FamilyGait) -> float:
    """The ξ of a gait's trial seeds: the family's (``separate``: its own parameter)."""
    return float(gait.family.describe(gait.theta).get("xi", gait.family.xi))


def _lone(searcher: Searcher, prob: Problem) -> tuple[FamilyGait, Verdict]:
    """The NLP gait and its verdict when the refinement tried nothing (limits exceeded)."""
    gait, amp, xi = prob.make(prob.start)
    model = searcher.model
    cell = Cell.two_wave(model.leg_cm, amp, xi)
    (verdict,) = verdicts(
        model, [gait], [cell], Protocol(seed=searcher.seed), searcher.limits.torque
    )
    return gait, verdict


def _scan_solution(start: tuple[float, Branch, bool], status: str) -> NlpSolution:
    """The scan's first start as a stand-in when IPOPT fails (its branch holds any limit)."""
    amplitude, piece, _ = start
    return NlpSolution(
        theta=np.array([amplitude]),
        peak=amplitude,
        fold_phases=[float(piece.phases[-1])],
        branches=[piece.z],
        torque_peak=0.0,
        status=f"scan start (IPOPT: {status})",
        start_phases=[float(piece.phases[0])],
        torques=[],
    )


def _limit_solution(a_max: float, status: str) -> NlpSolution:
    """The amplitude limit as a stand-in when the scan finds no start (no torque limit)."""
    return NlpSolution(
        theta=np.array([a_max]),
        peak=a_max,
        fold_phases=[math.nan],
        branches=[np.empty((0, 2))],
        torque_peak=0.0,
        status=f"amplitude limit ({status})",
        start_phases=[math.nan],
        torques=[],
    )


def _as_branch(sol: NlpSolution) -> tuple[Branch, bool]:
    """The NLP's inverted branch as a tracked piece and its exit flag (a warm start)."""
    z = sol.branches[0]
    phases = np.linspace(sol.start_phases[0], sol.fold_phases[0], len(z))
    return Branch(phases, z), bool(abs(z[-1, 0] - math.pi) >= FOLD_ROLL - 1e-6)
