r"""The optimal-gait search: NLP optima re-checked, and refined, by the exact rollout.

For the two-wave family at one ξ the search (1) finds starting points with a smooth rollout
(:func:`optimize.rest.track`, with falls) from the inverted state on an amplitude grid, in
ascending batches, keeping the first :data:`NLP_STARTS` amplitudes at which the body leaves
the inverted capture band (or the previous ξ's optimum, a warm start), (2) solves the
righting NLP (:func:`optimize.righting.solve_righting`) from each and keeps the smallest,
and (3) runs the exact quasi-static rollout (:func:`landscape.rollout.rollouts`, nominal
trial) of the optimum. If it does not right there, the amplitudes are raised in steps of
:data:`REFINE_STEP` (at most :data:`REFINE_STEPS`, rolled out at once) and the first gait that
rights is reported; if none does, the result says so (``rights_in_rollout`` false). If it
rights, amplitudes down to REFINE_STEPS steps below are tried too, and the lowest of the
unbroken righting run is reported. When IPOPT fails at a ξ and no torque limit is set, the
climb starts from the scan's first start instead (``nlp.status`` says so).

A richer family starts from the best two-wave gait it contains and falls back to it whenever
its own optimum is not better or does not right in the rollout, so it is never worse.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from landscape.rollout import Rollout, rollouts
from optimize.families import Family, FamilyGait
from optimize.rest import Branch, RestCalculus, track
from optimize.righting import CAPTURE, Limits, NlpSolution, SolverFailure, solve_righting
from optimize.symbolic import SymbolicRobot
from reduced.gait import DEFAULT_PERIOD
from reduced.model import RobotModel
from reduced.protocol import GRID_XIS, Perturbation

SCAN_AMPLITUDES = math.pi / 48 * np.arange(1, 25)  # [rad] starting-point grid
SCAN_PHASES = 97  # phase samples of the starting-point tracker over one cycle
NLP_STARTS = 2  # smallest qualifying scan amplitudes the NLP is started from
SCAN_BATCH = 6  # amplitudes tracked together
REFINE_STEP = math.pi / 192  # [rad] amplitude step of the rollout refinement
REFINE_STEPS = 8
A_MAX = math.pi / 2  # [rad] largest amplitude searched
FREE_START_MARGIN = 0.05  # relative amplitude margin of a richer family's starting gait
TORQUE_FRACTION = 0.2  # default torque limit as a fraction of stall


@dataclass
class Optimum:
    """An optimal gait and how it was confirmed.

    Attributes:
        gait: The gait (family and parameters).
        peak_rad: Its peak joint amplitude [rad] (the reported A*).
        nlp_peak_rad: Peak amplitude of the NLP optimum before the rollout refinement [rad].
        fold_phase_rad: Phase at which the NLP's inverted branch folds [rad].
        rights_in_rollout: Whether the exact rollout rights once per cycle with ``gait``.
        rollout: That rollout.
        torque_peak_Nm: Largest |τ_j| along the rollout's rest states, per joint [N·m].
        torque_limit_Nm: The torque limit per joint [N·m], or None.
        nlp: The NLP solution.
        refine_steps: Rollout refinement steps taken (negative: down from the NLP optimum).
        fallback: Whether a richer family fell back to the two-wave gait it contains.
        seconds: Wall time of the search [s].
    """

    gait: FamilyGait
    peak_rad: float
    nlp_peak_rad: float
    fold_phase_rad: float
    rights_in_rollout: bool
    rollout: Rollout
    torque_peak_Nm: np.ndarray  # noqa: N815
    torque_limit_Nm: np.ndarray | None  # noqa: N815
    nlp: NlpSolution
    refine_steps: int = 0
    fallback: bool = False
    seconds: float = 0.0

    @property
    def family(self) -> Family:
        """The gait family."""
        return self.gait.family

    @property
    def torque_binds(self) -> bool:
        """Whether the NLP's torque constraint is active at the optimum (within 1 %)."""
        return self.torque_limit_Nm is not None and self.nlp.torque_peak >= 0.99


class Searcher:
    """The search for one robot: its CasADi functions are built once and reused.

    Args:
        model: The robot.
        torque_fraction: Torque limit as a fraction of stall; ``None`` for no limit.
        period: Gait period T [s].
    """

    def __init__(
        self,
        model: RobotModel,
        torque_fraction: float | None = TORQUE_FRACTION,
        period: float = DEFAULT_PERIOD,
    ) -> None:
        self.model = model
        self.calc = RestCalculus(SymbolicRobot(model))
        torque = None if torque_fraction is None else torque_fraction * model.effort_limit
        self.limits = Limits(
            model.joint_lower, model.joint_upper, model.velocity_limit, torque, period
        )
        self.a_max = float(min(A_MAX, np.min(model.joint_upper), -np.max(model.joint_lower)))

    def _scan(self, family: Family) -> list[tuple[float, Branch, bool]]:
        """The first :data:`NLP_STARTS` (amplitude, exit piece, exit flag) of the scan whose
        smooth rollout from the inverted state leaves its capture band
        (:meth:`optimize.rest.Branch.exit_segment`).

        Amplitudes are tracked in ascending batches of :data:`SCAN_BATCH`.
        """
        phases = np.linspace(0.0, 2 * math.pi, SCAN_PHASES)
        amps = SCAN_AMPLITUDES[self.a_max >= SCAN_AMPLITUDES]
        found: list[tuple[float, Branch, bool]] = []
        for lo in range(0, len(amps), SCAN_BATCH):
            batch = amps[lo : lo + SCAN_BATCH]
            thetas = np.array([family.from_two_wave(a) for a in batch])
            branches = track(
                self.model,
                lambda phi, thetas=thetas: family.angles_batch(thetas, phi),
                phases,
                np.array([math.pi, 0.0]),
                self.calc.beta,
            )
            for a, b in zip(batch, branches, strict=True):
                exit_ = b.exit_segment(math.pi, CAPTURE)
                if exit_ is not None:
                    found.append((float(a), *exit_))
            if len(found) >= NLP_STARTS:
                break
        return found[:NLP_STARTS]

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

    def two_wave(self, xi: float, warm: Optimum | None = None) -> Optimum:
        """A*(ξ): the minimal righting two-wave amplitude at ``xi``, confirmed by rollout."""
        t0 = time.perf_counter()
        family = Family("two-wave", self.model.roles, float(xi))
        sol = None
        if warm is not None:
            try:
                sol = self._solve(family, [(warm.nlp.theta[:1], *_as_branch(warm.nlp))])
            except SolverFailure:
                sol = None
        if sol is None:
            starts = self._scan(family)
            try:
                sol = self._solve(family, [(family.from_two_wave(a), b, e) for a, b, e in starts])
            except SolverFailure as err:
                if self.limits.torque is not None or not starts:
                    raise
                sol = _scan_solution(starts[0], err.status)  # the rollout climbs from there
        return self._confirm(family, sol, t0)

    def free_form(self, name: str, base: Optimum) -> Optimum:
        """The optimum of family ``name`` started from (and never worse than) ``base``.

        ``base`` may come from a search without torque limit (a start only); the fallback to
        it is then not allowed when this search has one, and failure raises.
        """
        t0 = time.perf_counter()
        xi = base.family.xi
        family = Family(name, self.model.roles, xi)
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
        )
        start = path.exit_segment(math.pi, CAPTURE) or _as_branch(base.nlp)
        try:
            sol = self._solve(family, [(theta0, *start)])
        except SolverFailure:
            if may_fall_back:
                return fallback
            raise
        found = self._confirm(family, sol, t0)
        better = found.rights_in_rollout and found.peak_rad <= base.peak_rad
        if better or not may_fall_back:
            return found
        fallback.seconds = time.perf_counter() - t0
        return fallback

    def best_two_wave(self, xis: np.ndarray = GRID_XIS) -> tuple[Optimum, list[Optimum]]:
        """A*(ξ) over ``xis`` (warm-started along ξ) and the best righting one."""
        curve, warm = [], None
        for xi in xis:
            try:
                opt = self.two_wave(float(xi), warm)
            except SolverFailure:
                curve.append(None)
                continue
            curve.append(opt)
            warm = opt
        righting = [o for o in curve if o is not None and o.rights_in_rollout]
        if not righting:
            raise SolverFailure("no two-wave gait rights in the rollout", "the grid of ξ")
        return min(righting, key=lambda o: o.peak_rad), curve

    def _confirm(self, family: Family, sol: NlpSolution, t0: float) -> Optimum:
        """Roll the optimum out, then move its amplitudes to the edge of the righting window.

        If it rights, up to :data:`REFINE_STEPS` steps of :data:`REFINE_STEP` down are tried
        and the lowest amplitude of the unbroken righting run is kept; if not, the amplitudes
        are raised (first by REFINE_STEP, then by twice that) until it rights or reaches the
        joint or speed limits.
        """
        peak = max(sol.peak, 1e-9)
        none = [Perturbation.none()]

        def gaits_at(offsets: np.ndarray) -> list[FamilyGait]:
            scales = 1.0 + offsets / peak
            return [_scaled(family, sol.theta, s, self.limits.period) for s in scales if s > 0]

        def rolled(gaits: list[FamilyGait]) -> list[Rollout]:
            return [r[0] for r in rollouts(self.model, gaits, [none] * len(gaits))] if gaits else []

        steps = np.arange(1, REFINE_STEPS + 1)
        gait = gaits_at(np.zeros(1))[0]
        run, k = rolled([gait])[0], 0
        first = gait, run
        if run.rights():
            below = gaits_at(-REFINE_STEP * steps)
            for j, (g, r) in enumerate(zip(below, rolled(below), strict=True), start=1):
                if not r.rights():
                    break
                gait, run, k = g, r, -j
        else:
            offset, step = 0.0, REFINE_STEP
            while not run.rights():
                above = [
                    g
                    for g in gaits_at(offset + step * steps)
                    if g.peak_amplitude() <= self.a_max
                    and g.peak_speed() <= float(self.limits.speed.min())
                ]
                if not above:
                    break
                runs = rolled(above)
                hit = next((i for i, r in enumerate(runs) if r.rights()), None)
                i = len(runs) - 1 if hit is None else hit
                k += i + 1
                if hit is not None:
                    gait, run = above[i], runs[i]
                offset, step = offset + step * REFINE_STEPS, 2 * REFINE_STEP
            if not run.rights():
                (gait, run), k = first, 0
        return Optimum(
            gait=gait,
            peak_rad=gait.peak_amplitude(),
            nlp_peak_rad=sol.peak,
            fold_phase_rad=sol.fold_phases[0],
            rights_in_rollout=run.rights(),
            rollout=run,
            torque_peak_Nm=self.rollout_torques(gait, run),
            torque_limit_Nm=self.limits.torque,
            nlp=sol,
            refine_steps=k,
            seconds=time.perf_counter() - t0,
        )

    def rollout_torques(self, gait: FamilyGait, run: Rollout) -> np.ndarray:
        """Largest supported gravity torque per joint along a rollout's rest states [N·m]."""
        Q = gait.angles_at_phase(run.phase, self.model.roles)
        f = self.calc.robot.supported_torques.map(len(Q))
        tau = np.array(f(Q.T, run.up.T, self.calc.beta))
        return np.abs(tau).max(axis=1)


def _scaled(family: Family, theta: np.ndarray, scale: float, period: float) -> FamilyGait:
    """The gait with every amplitude parameter of θ multiplied by ``scale``."""
    theta = np.array(theta, dtype=float)
    n = family.n_joints
    amp = {"two-wave": [0], "separate": [0, 1], "per-joint": list(range(n))}.get(
        family.name, list(range(n)) + list(range(2 * n, 3 * n))
    )
    theta[amp] *= scale
    return FamilyGait(family, tuple(float(x) for x in theta), period)


def _scan_solution(start: tuple[float, Branch, bool], status: str) -> NlpSolution:
    """The scan's first start as a stand-in when IPOPT fails (no torque limit to keep)."""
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


def _as_branch(sol: NlpSolution) -> tuple[Branch, bool]:
    """The NLP's inverted branch as a tracked piece and its exit flag (a warm start)."""
    z = sol.branches[0]
    phases = np.linspace(sol.start_phases[0], sol.fold_phases[0], len(z))
    return Branch(phases, z), bool(abs(z[-1, 0] - math.pi) >= CAPTURE - 1e-6)
