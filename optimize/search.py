r"""The optimal-gait search: NLP optima re-checked, and refined, by the exact rollout.

For the two-wave family at one ξ the search (1) finds starting points with a smooth rollout
(:func:`optimize.rest_branches.track`, with falls) from the inverted state on an amplitude grid, in
ascending batches, keeping the smallest amplitude at which the body leaves the inverted
capture band (a gait is tracked only until it has left it; :mod:`optimize.start_scan`), (2)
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
from dataclasses import replace

import numpy as np

from optimize.confirm import Problem, Verdict, refine, trial_torques, verdicts
from optimize.families import Family, FamilyGait
from optimize.nlp import FOLD_ROLL, Limits, NlpSolution, SolverFailure, solve_righting
from optimize.optimum import Optimum
from optimize.rest_branches import Branch, RestCalculus, track
from optimize.start_scan import BAND, SCAN_PHASES, Start, scan
from optimize.symbolic import SymbolicRobot
from reduced.gait import DEFAULT_PERIOD
from reduced.model.robot import RobotModel
from reduced.protocol import GRID_XIS, Cell, Protocol

A_MAX = math.pi / 2  # [rad] largest amplitude searched
FREE_START_MARGIN = 0.05  # relative amplitude margin of a richer family's starting gait
TORQUE_FRACTION = 1.0  # default torque limit as a fraction of stall (the servo's stall torque)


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

    def _scan(self, families: list[Family]) -> list[tuple[list[Start], bool]]:
        """Per family, the scan's starts and whether they hold the torque limit
        (:func:`optimize.start_scan.scan`)."""
        return scan(
            self.model,
            self.calc,
            families,
            a_max=self.a_max,
            torque=self.limits.torque,
            progress=lambda done, total: self._report("scan", done, total),
        )

    def _report(self, stage: str, done: int, total: int) -> None:
        if self.progress is not None:
            self.progress(stage, done, total)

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
                    starts=(math.pi,),
                    exits=(exit_,),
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

    def _nlp(self, family: Family, scan: tuple[list[Start], bool]) -> tuple[Family, NlpSolution]:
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
