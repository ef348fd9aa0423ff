r"""Righting as a nonlinear program: the smallest gait whose rest states fold away (IPOPT).

**Criterion.** For gait parameters θ of a family, follow a *branch*: the rest state of the
smooth landscape (:mod:`optimize.rest_branches`) starting at a phase φ_s within
:data:`FOLD_ROLL` of a start roll γ_s, sampled at M + 1 phases
:math:`\varphi_k = \varphi_s + k(\varphi^* - \varphi_s)/M`. φ_s is where the scan's smooth
rollout last landed inside the capture band (0 when the first fold already leaves it), so
earlier folds that keep the body inverted are allowed. The branch must

- be a rest state at every sample: :math:`\nabla_z f(z_k; q(\theta, \varphi_k)) = 0`, with
  :math:`\det H_k \ge 0` and :math:`\operatorname{tr} H_k \ge 0` (a minimum, k < M),
- move continuously: :math:`|z_{k+1} - z_k| \le \Delta` per component,
- end in a fold at φ* ∈ (φ_s, φ_s + 2π]: :math:`\det H_M = 0`, having rolled out of the
  start state's capture band, :math:`|\gamma_M - \gamma_s| \ge` :data:`FOLD_ROLL` (dropped
  when the scan saw the fall itself leave the band).

The search imposes it on the inverted branch (γ_s = π) only; several branches (e.g. also the
upright one, γ_s = 0) can be imposed on the same θ. Besides: joint limits, servo speed
:math:`\omega\,|\partial q/\partial\varphi| \le \dot q_\max` and the supported gravity
torque :math:`|\tau_j| \le` fraction × stall at every branch sample. The objective is the
peak amplitude s: :math:`s \ge a_j` for single-sinusoid families (amplitudes a_j, whose
limits and speeds are then exact), :math:`s \ge |q_j(\theta, \varphi_m)|` over
:data:`PEAK_SAMPLES` phases for the harmonic family (also for its limits and speeds).
IPOPT runs with a limited-memory Hessian, at most :data:`MAX_ITER` iterations; the smooth
height's gradient and Hessian in z are closed forms (:class:`optimize.rest_branches.RestCalculus`),
differentiated once by CasADi. The program is built once per family and branch count and
reused (φ_s, γ_s and ξ are its parameters, the exit condition a bound).

**What it guarantees.** On the smooth landscape (CoM height overestimated by at most
log(n)/β, n contact points), a solution is a gait along which the rest state the body holds
at φ_s, inside the inverted capture band, is followed continuously as a strict local minimum
until it disappears in a saddle-node fold after rolling at least π/4: the quasi-static body
must leave the inverted state. Its minimality is local (IPOPT, from the scan's starts). It
does not say where the body lands after the fold, nor that it keeps rolling once per cycle:
every optimum is re-checked, and its amplitude moved to the edge of the righting interval,
with the protocol's trials in the exact quasi-static rollout (:mod:`optimize.confirm`);
only what rights there (P_sr ≥ SUCCESS_P_SR) is called righting.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from optimize.families import Family
from optimize.rest_branches import Branch, RestCalculus
from reduced.errors import SelfRightError

FOLD_ROLL = math.pi / 4  # [rad] a branch starts within this roll of its start state, folds beyond
SAMPLES = 12  # M: phase intervals per branch
CONTINUITY = 0.5  # [rad] Δ: largest change of γ or θ between samples
FOLD_BISECTIONS = 14  # bisections locating a branch's fold for the starting point
PEAK_SAMPLES = 48  # phases at which peak amplitude, joint limits and speed are imposed
STARTS = (math.pi,)  # [rad] start roll of the branch: the inverted state
MAX_ITER = 30  # IPOPT iteration cap (its successes on the reference grid need fewer)
IPOPT_OPTIONS = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "ipopt.max_iter": MAX_ITER,
    "ipopt.tol": 1e-8,
    "ipopt.hessian_approximation": "limited-memory",
    "print_time": False,
}
_SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


class SolverFailure(SelfRightError):
    """IPOPT did not find a solution.

    Attributes:
        status: IPOPT's return status.
    """

    def __init__(self, status: str, what: str) -> None:
        self.status = status
        super().__init__(f"IPOPT failed on {what}: {status}")


@dataclass
class Limits:
    """The constraints a gait must respect.

    Attributes:
        lower: Joint lower limits (n,) [rad].
        upper: Joint upper limits (n,) [rad].
        speed: Joint speed limits (n,) [rad/s].
        torque: Torque limits (n,) [N·m] (a fraction of stall), or ``None`` for none.
        period: Gait period T [s].
    """

    lower: np.ndarray
    upper: np.ndarray
    speed: np.ndarray
    torque: np.ndarray | None
    period: float


@dataclass
class NlpSolution:
    """One IPOPT solution of the righting program.

    Attributes:
        theta: Gait parameters θ.
        peak: Peak amplitude s [rad].
        fold_phases: Phase φ* [rad] at which each branch folds.
        branches: Roll and pitch (M + 1, 2) [rad] along each branch.
        torque_peak: Largest |τ_j| / limit over the branch samples (0 without a torque limit).
        status: IPOPT's return status.
        start_phases: Phase φ_s [rad] at which each branch starts.
        torques: Supported torques (n, M + 1) [N·m] along each branch.
    """

    theta: np.ndarray
    peak: float
    fold_phases: list[float]
    branches: list[np.ndarray]
    torque_peak: float
    status: str
    start_phases: list[float] = field(default_factory=list)
    torques: list[np.ndarray] = field(default_factory=list)


def _guess(
    calc: RestCalculus, family: Family, theta: np.ndarray, branch: Branch, samples: int
) -> tuple[float, np.ndarray]:
    """Fold phase and rest states (samples + 1, 2) [rad] at the NLP's phases for a branch.

    The fold is first located by bisection between the branch's last sample and one sample
    step beyond it, so that the NLP starts close to det H = 0. The last state is the
    bisection's own: Newton from the branch's last sample can land in another basin there,
    and IPOPT then rarely converges.
    """
    model = calc.robot.model
    lo = float(branch.phases[-1])
    step = float(np.diff(branch.phases).mean()) if len(branch.phases) > 1 else 0.05
    hi, z_lo = lo + step, branch.z[-1]
    for _ in range(FOLD_BISECTIONS):
        mid = 0.5 * (lo + hi)
        q = np.array(family.angles_function()(theta, mid)).T
        z_mid = Branch(np.array([lo]), z_lo[None]).resample(model, q, np.array([mid]), calc.beta)
        _, g, H = calc.local(q[0], z_mid[0])
        alive = np.abs(np.array(g)).max() < 1e-8 and np.linalg.eigvalsh(np.array(H))[0] > 0
        if alive and np.abs(z_mid[0] - z_lo).max() < CONTINUITY:
            lo, z_lo = mid, z_mid[0]
        else:
            hi = mid
    phases = np.linspace(float(branch.phases[0]), lo, samples + 1)
    angles = np.array(family.angles_function().map(samples)(theta, phases[None, :-1])).T
    z = branch.resample(calc.robot.model, angles, phases[:-1], calc.beta)
    return lo, np.vstack([z, z_lo])


def solve_righting(
    calc: RestCalculus,
    family: Family,
    theta0: np.ndarray,
    guesses: Sequence[Branch],
    limits: Limits,
    a_max: float,
    *,
    starts: Sequence[float] = STARTS,
    exits: Sequence[bool] | None = None,
    samples: int = SAMPLES,
    cache: dict | None = None,
) -> NlpSolution:
    """Minimise the peak amplitude subject to the folding of every branch (see module doc).

    Args:
        calc: The robot's rest calculus.
        family: The gait family.
        theta0: Starting parameters.
        guesses: One fold-free tracked piece per start roll: the starting point; its first
            phase is the (fixed) phase φ_s at which the branch starts.
        limits: Joint, speed and torque limits.
        a_max: Largest amplitude allowed [rad].
        starts: Start rolls γ_s [rad] of the branches.
        exits: Per branch, whether its fold must lie out of the capture band (default all);
            ``False`` when the scan found the fall itself leaving the band.
        samples: M.
        cache: Where built solvers are kept for reuse (one per family name, branch count and
            M; φ_s, γ_s, ξ and the exit conditions are parameters and bounds), or ``None``.
            Only for the same ``calc`` and ``limits``.

    Raises:
        SolverFailure: IPOPT's status is not a success.
    """
    exits = [True] * len(starts) if exits is None else list(exits)
    key = (family.name, family.roles, len(starts), samples)
    built = None if cache is None else cache.get(key)
    if built is None:
        built = _Program(calc, family, limits, len(starts), samples)
        if cache is not None:
            cache[key] = built
    return built.solve(calc, family, theta0, guesses, a_max, starts=starts, exits=exits)


class _Program:
    """The righting NLP of one family and branch count, built once (see module doc).

    Parameters p = (φ_s per branch, γ_s per branch, ξ); x = (θ, s, then φ* and the branch
    states Z per branch).
    """

    def __init__(
        self, calc: RestCalculus, family: Family, limits: Limits, branches: int, samples: int
    ) -> None:
        n = family.n_joints
        self.samples, self.branches, self.n_params = samples, branches, family.n_params
        theta = ca.MX.sym("theta", family.n_params)
        s = ca.MX.sym("s")
        p = ca.MX.sym("p", 2 * branches + 1)
        xi = p[2 * branches]
        th_sx, phi_sx, xi_sx = ca.SX.sym("t", family.n_params), ca.SX.sym("f"), ca.SX.sym("x")
        angles = ca.Function(
            "q", [th_sx, phi_sx, xi_sx], [family.angles_expr(th_sx, phi_sx, xi_sx)]
        )
        x, g, lbg, ubg = [theta, s], [], [], []
        self.exit_rows: list[int] = []

        def add(expr: ca.MX, lo: float | np.ndarray, hi: float | np.ndarray) -> None:
            size = expr.numel()
            g.append(ca.vec(expr))
            lbg.append(np.broadcast_to(lo, (size,)).ravel())
            ubg.append(np.broadcast_to(hi, (size,)).ravel())

        conditions = calc.conditions.map(samples + 1)
        ramp = np.linspace(0.0, 1.0, samples + 1)[None, :]
        taus = []
        for b in range(branches):
            phi_s, gamma_s = p[b], p[branches + b]
            phi = ca.MX.sym("phi")
            z_flat = ca.MX.sym("Z", 2 * (samples + 1))
            Z = ca.reshape(z_flat, 2, samples + 1)  # column k = (γ_k, θ_k)
            x += [phi, z_flat]
            Q = angles.map(samples + 1)(theta, phi_s + (phi - phi_s) * ramp, xi)
            grad, det, tr = conditions(Q, Z)
            tau = calc.torques.map(samples + 1)(Q, Z)
            add(grad, 0.0, 0.0)
            add(det[:-1], 0.0, np.inf)
            add(tr[:-1], 0.0, np.inf)
            add(det[-1], 0.0, 0.0)
            add(Z[:, 1:] - Z[:, :-1], -CONTINUITY, CONTINUITY)
            add(Z[0, 0] - gamma_s, -FOLD_ROLL, FOLD_ROLL)
            self.exit_rows.append(sum(len(v) for v in lbg))
            add((Z[0, -1] - gamma_s) ** 2, FOLD_ROLL**2, np.inf)  # lower bound -inf: no exit
            if limits.torque is not None:
                add(tau / limits.torque[:, None], -1.0, 1.0)
            taus.append(tau)

        omega = 2 * math.pi / limits.period
        amps = family.amplitudes_expr(theta)
        if amps is not None:  # single sinusoids: peak |q_j| and speed are amplitude and amplitude·ω
            reach = np.minimum(limits.upper, -limits.lower)
            add(s - amps, 0.0, np.inf)
            add(amps / reach, -np.inf, 1.0)
            add(omega * amps / limits.speed, -np.inf, 1.0)
        else:
            peak_phases = np.linspace(0.0, 2 * math.pi, PEAK_SAMPLES, endpoint=False)[None, :]
            q_peak = angles.map(PEAK_SAMPLES)(theta, peak_phases, xi)
            dq_expr = ca.jacobian(family.angles_expr(th_sx, phi_sx, xi_sx), phi_sx)
            dq = ca.Function("dq", [th_sx, phi_sx, xi_sx], [dq_expr])
            dq_peak = dq.map(PEAK_SAMPLES)(theta, peak_phases, xi)
            add(ca.repmat(s, n, PEAK_SAMPLES) - q_peak, 0.0, np.inf)
            add(ca.repmat(s, n, PEAK_SAMPLES) + q_peak, 0.0, np.inf)
            lo, hi = np.repeat(limits.lower, PEAK_SAMPLES), np.repeat(limits.upper, PEAK_SAMPLES)
            add(q_peak, lo, hi)
            add(omega * dq_peak / limits.speed[:, None], -1.0, 1.0)

        x_all = ca.vertcat(*x)
        nlp = {"x": x_all, "p": p, "f": s, "g": ca.vertcat(*g)}
        self.solver = ca.nlpsol("righting", "ipopt", nlp, IPOPT_OPTIONS)
        self.lbg, self.ubg = np.concatenate(lbg), np.concatenate(ubg)
        self.torques = ca.Function("taus", [x_all, p], taus)
        self.peak_angles = angles.map(PEAK_SAMPLES)
        self.torque_limit = limits.torque

    def solve(
        self,
        calc: RestCalculus,
        family: Family,
        theta0: np.ndarray,
        guesses: Sequence[Branch],
        a_max: float,
        *,
        starts: Sequence[float],
        exits: Sequence[bool],
    ) -> NlpSolution:
        """One IPOPT run from ``theta0`` and the tracked ``guesses`` (see solve_righting)."""
        samples, size = self.samples, 2 * (self.samples + 1)
        lo_t, hi_t = family.bounds(a_max)
        phases = np.linspace(0.0, 2 * math.pi, PEAK_SAMPLES)[None]
        xi = float(family.xi)
        s0 = float(np.abs(np.array(self.peak_angles(theta0, phases, xi))).max())
        x0, lbx, ubx = [theta0, [s0]], [lo_t, [0.0]], [hi_t, [a_max]]
        phi_starts = [float(guess.phases[0]) for guess in guesses]
        for phi_s, guess in zip(phi_starts, guesses, strict=True):
            phi_end, z_guess = _guess(calc, family, theta0, guess, samples)
            x0 += [[phi_end], z_guess.ravel()]
            lbx += [[phi_s + 1e-3], np.full(size, -np.inf)]
            ubx += [[phi_s + 2 * math.pi], np.full(size, np.inf)]
        lbg = self.lbg.copy()
        for row, exit_ in zip(self.exit_rows, exits, strict=True):
            lbg[row] = FOLD_ROLL**2 if exit_ else -np.inf
        params = np.concatenate([phi_starts, list(starts), [xi]])
        try:
            sol = self.solver(
                x0=np.concatenate([np.ravel(v) for v in x0]),
                p=params,
                lbx=np.concatenate([np.ravel(v) for v in lbx]),
                ubx=np.concatenate([np.ravel(v) for v in ubx]),
                lbg=lbg,
                ubg=self.ubg,
            )
        except RuntimeError as err:
            raise SolverFailure(str(err), f"the {family.name} family") from err
        status = self.solver.stats()["return_status"]
        if status not in _SUCCESS:
            raise SolverFailure(status, f"the {family.name} family")
        xs = np.array(sol["x"]).ravel()
        p = self.n_params
        out_theta, peak = xs[:p], float(xs[p])
        offset, folds, paths = p + 1, [], []
        for _ in starts:
            folds.append(float(xs[offset]))
            paths.append(xs[offset + 1 : offset + 1 + size].reshape(samples + 1, 2))
            offset += 1 + size
        out = self.torques(xs, params)
        torques = [np.array(t) for t in (out if isinstance(out, tuple) else (out,))]
        ratio = 0.0
        if self.torque_limit is not None:
            ratio = float(max(np.abs(t / self.torque_limit[:, None]).max() for t in torques))
        return NlpSolution(out_theta, peak, folds, paths, ratio, status, phi_starts, torques)
