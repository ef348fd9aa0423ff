"""Quasi-static joint torques: against PyBullet on settled shapes, and as a limit on A*.

**Model vs PyBullet.** For a few two-wave gaits of the 0 and 11 cm reference robots, 16
shapes along the cycle are each put down in three orientations (inverted, on the side,
upright), descended to their exact rest state and held still in PyBullet for 5 s
(:func:`validation.held_shapes.hold`). Shapes that come to rest where predicted are kept, and
the servos' applied torques are compared with

- the elastic-plate model of :func:`landscape.statics.rest_torques` (shares balanced), and
- the softmax shares of the NLP's smooth model (``SymbolicRobot.supported_torques``, β = 1000
  /m) evaluated at the same exact rest state,

as the largest joint's |model − PyBullet| per shape (median, 90th percentile, max).

**Torque limit.** The best two-wave gait over the 16 ξ of the grid (``Searcher.best_two_wave``)
for each robot without a limit and under :data:`FRACTIONS` of stall, each optimum also run in
PyBullet (the protocol's 5 seeded trials) with its servo torques sampled every 4 steps (the
largest joint's |τ| per sample: median, 90th and 99th percentile, share above the limit), then
the richer families started from the best two-wave gait within :data:`FREE_FORM_FRACTION` of
stall: how far below it they get, within the same limit.

Run: ``python benchmarks/torque.py`` (several minutes; the machine may be shared).
"""

from __future__ import annotations

import math
import time

import numpy as np

from landscape.descent import descend
from landscape.statics import rest_torques
from optimize.nlp import SolverFailure
from optimize.search import Optimum, Searcher
from optimize.symbolic import SymbolicRobot
from reduced.gait import Gait
from reduced.model.loading import load_robot
from reduced.model.roll import roll_frame, up_direction
from reduced.protocol import TRIALS, perturbation, trial_seed
from validation.held_shapes import hold
from validation.sim import SimConfig, Simulator

CASES = [(0.0, 0.0736, 0.0), (0.0, math.pi / 4, 0.0), (0.11, 0.4091, 0.2), (0.11, math.pi / 4, 0.5)]
PHASES = np.linspace(0.0, 2 * math.pi, 17)[:-1]  # [rad]
STARTS = (math.pi, math.pi / 2, 0.0)  # [rad] roll of the placement before descending
BETA = 1000.0  # [1/m]: the search's sharpness
MOVED = 0.05  # [unit]: a held shape that ends this far from the predicted up is dropped
FRACTIONS = (None, 0.35, 0.3, 0.25, 0.2)  # torque limits as fractions of stall
FREE_FORM_FRACTION = {0.0: 0.2, 0.11: 0.3}  # per leg length [m]
FREE_FORMS = ("separate", "per-joint", "harmonic")


def _stats(errors: list[float]) -> str:
    e = np.array(errors)
    return f"median {np.median(e):.3f}  p90 {np.percentile(e, 90):.3f}  max {e.max():.3f} N·m"


def bench_case(leg_m: float, amplitude: float, xi: float) -> None:
    """One gait: rest torques of the plate model and of the softmax shares vs PyBullet."""
    model = load_robot(None, leg_m)
    robot = SymbolicRobot(model)
    gait = Gait(amplitude, amplitude, xi)
    plate, soft, peaks = [], [], []
    t0 = time.perf_counter()
    with Simulator(model) as sim:
        for phase in PHASES:
            q = gait.angles_at_phase([phase], model.roles)[0]
            R, o = model.link_placements(q)
            frame = roll_frame(R, o[0], o[-1])
            for gamma0 in STARTS:
                pts = model.body_points(q) - model.com(q)
                d, _, _ = descend(pts[None], -up_direction(gamma0, 0.0, frame)[None])
                up = -d[0]
                held = hold(sim, q, up)
                if np.linalg.norm(held.up - up) > MOVED or held.speed > SimConfig().settle_speed:
                    continue
                tau = rest_torques(model, q[None], up[None])[0]
                tau_soft = np.array(robot.supported_torques(q, up, BETA)).ravel()
                plate.append(float(np.abs(tau - held.torques).max()))
                soft.append(float(np.abs(tau_soft - held.torques).max()))
                peaks.append((np.abs(held.torques).max(), np.abs(tau).max()))
    peak = np.array(peaks)
    print(
        f"\nleg {leg_m * 100:g} cm, A = {amplitude:.4f} rad, ξ = {xi:g}: {len(peaks)} of "
        f"{len(PHASES) * len(STARTS)} shapes at rest where predicted "
        f"({time.perf_counter() - t0:.1f} s)"
    )
    print(f"  largest |τ|: PyBullet {peak[:, 0].max():.3f}, plate model {peak[:, 1].max():.3f} N·m")
    print(f"  plate model   − PyBullet: {_stats(plate)}")
    print(f"  softmax shares − PyBullet: {_stats(soft)}")


def _line(opt: Optimum) -> str:
    return (
        f"A* = {opt.peak_rad:.4f} rad ({math.degrees(opt.peak_rad):5.2f}°) at ξ = "
        f"{opt.family.xi:.1f}, peak torque {opt.torque_peak_Nm.max():.3f} N·m, "
        f"binds {opt.torque_binds}"
    )


class _TorqueSampler:
    """Trial observer: the largest joint's applied servo torque [N·m] every few steps."""

    every = 4

    def __init__(self) -> None:
        self.samples: list[float] = []

    def __call__(self, sim: Simulator, t: float) -> None:
        joints = list(range(sim.model.n_joints))
        states = sim.p.getJointStates(sim.body, joints, physicsClientId=sim.client)
        self.samples.append(max(abs(s[3]) for s in states))


def _dynamic(model: object, opt: Optimum) -> str:
    """PyBullet's servo torques over the protocol's trials of an optimum, and their rolls."""
    sampler, rolls = _TorqueSampler(), []
    leg_cm = model.leg_cm
    with Simulator(model) as sim:
        for k in range(TRIALS):
            seed = trial_seed(0, leg_cm, opt.peak_rad, opt.family.xi, k)
            trial = sim.trial(opt.gait, perturbation(seed), observer=sampler)
            rolls.append(math.nan if trial.count is None else trial.count.rolls_per_cycle)
    tau = np.array(sampler.samples)
    limit = math.inf if opt.torque_limit_Nm is None else float(opt.torque_limit_Nm.max())
    return (
        f"PyBullet |τ| median {np.median(tau):.2f}, p90 {np.percentile(tau, 90):.2f}, p99 "
        f"{np.percentile(tau, 99):.2f} N·m, {100 * np.mean(tau > limit):.0f} % of samples above "
        f"the limit; rolls/cycle {' '.join(f'{r:.2f}' for r in rolls)}"
    )


def bench_limit(leg_m: float) -> None:
    """A* over the ξ grid under torque limits, then the free forms within one."""
    model = load_robot(None, leg_m)
    stall = float(model.effort_limit.max())
    print(f"\nleg {leg_m * 100:g} cm: best two-wave gait of the 16 ξ under a torque limit")
    bases: dict[float | None, Optimum] = {}
    for fraction in FRACTIONS:
        name = "no limit" if fraction is None else f"{fraction:g} × stall = {fraction * stall:.2f}"
        t0 = time.perf_counter()
        try:
            best, curve = Searcher(model, fraction).best_two_wave()
        except SolverFailure as err:
            print(f"  {name:<22} none ({err.status}); {time.perf_counter() - t0:.1f} s")
            continue
        bases[fraction] = best
        n_ok = sum(o is not None and o.meets_limits for o in curve)
        print(f"  {name:<22} {_line(best)}; {n_ok}/16 ξ right; {time.perf_counter() - t0:.1f} s")
        print(f"  {'':<22} {_dynamic(model, best)}")
    fraction = FREE_FORM_FRACTION[leg_m]
    if fraction not in bases:
        return
    base = bases[fraction]
    searcher = Searcher(model, fraction)
    for family in FREE_FORMS:
        t0 = time.perf_counter()
        try:
            found = searcher.free_form(family, base)
        except SolverFailure as err:
            print(f"  {family:<9} within {fraction:g} × stall: failed ({err.status})")
            continue
        print(
            f"  {family:<9} within {fraction:g} × stall: {_line(found)}, "
            f"{base.peak_rad - found.peak_rad:.4f} rad below two-wave, meets limits "
            f"{found.meets_limits}, fallback {found.fallback}; {time.perf_counter() - t0:.1f} s"
        )


def main() -> None:
    print("Joint torques of settled shapes: quasi-static model vs PyBullet servo torques")
    for case in CASES:
        bench_case(*case)
    for leg_m in (0.0, 0.11):
        bench_limit(leg_m)


if __name__ == "__main__":
    main()
