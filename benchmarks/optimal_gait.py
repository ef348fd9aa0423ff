"""Benchmark of the optimal-gait search: A*(ξ) over the grid, free-form gaits, torque.

Prints, for the 0 and 11 cm reference robots: A*(ξ) from the NLP (refined by the protocol's
trials in the exact rollout, P_sr ≥ SUCCESS_P_SR) beside the brute-force rollout search on
a π/96 amplitude grid (landscape.diagram.minimal_righting_amplitude, the same 5 seeded
trials per cell), the time of all 16 ξ with the share of the scan's smooth rest-state
tracking (and of the brute force on the protocol's π/24 grid for scale), then the free-form
families started from the best two-wave gait, and the quasi-static joint torque at the
optimum against the 1/5-of-stall limit.

Run: ``python benchmarks/optimal_gait.py`` (a few minutes; the machine may be shared).
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from landscape.diagram import minimal_righting_amplitude, predict_diagram
from optimize.nlp import SolverFailure
from optimize.search import Searcher
from reduced.model.loading import load_robot
from reduced.protocol import GRID_XIS

REFERENCE_AMPLITUDES = math.pi / 96 * np.arange(1, 49)  # [rad]
AGREEMENT = math.pi / 48  # [rad]
FREE_FORMS = ("separate", "per-joint", "harmonic")


def _fmt(a: float | None) -> str:
    return "   —   " if a is None else f"{a:.4f} ({a / math.pi * 48:5.2f}π/48)"


def bench_leg(leg_m: float) -> None:
    """A*(ξ) of one robot, NLP vs brute force, free forms and torque."""
    model = load_robot(None, leg_m)
    searcher = Searcher(model, None)
    scan, t_scan = searcher._scan, [0.0]

    def timed_scan(families: list) -> list:  # the smooth rest-state tracking's share
        t = time.perf_counter()
        out = scan(families)
        t_scan[0] += time.perf_counter() - t
        return out

    searcher._scan = timed_scan
    t0 = time.perf_counter()
    best, curve = searcher.best_two_wave(GRID_XIS)
    t_nlp = time.perf_counter() - t0
    del searcher._scan
    t0 = time.perf_counter()
    refs = [minimal_righting_amplitude(model, float(x), REFERENCE_AMPLITUDES) for x in GRID_XIS]
    t_ref = time.perf_counter() - t0
    t0 = time.perf_counter()
    predict_diagram([(model.leg_cm, model)])
    t_grid = time.perf_counter() - t0
    print(f"\n=== leg {leg_m * 100:g} cm ===")
    print(
        f"  A*(ξ) over {len(GRID_XIS)} ξ: {t_nlp:.2f} s (of which the scan's rest-state "
        f"tracking {t_scan[0]:.2f} s)"
    )
    print("  ξ    A*(ξ) NLP+rollout [rad]   NLP alone            brute force [rad]      |Δ|≤π/48")
    agree = 0
    for xi, opt, ref in zip(GRID_XIS, curve, refs, strict=True):
        a = opt.peak_rad if opt is not None and opt.rights_in_rollout else None
        stand_in = opt is None or opt.nlp.status.startswith(("scan", "amplitude"))
        nlp = None if stand_in else opt.nlp_peak_rad
        ok = (a is None and ref is None) or (
            a is not None and ref is not None and abs(a - ref) <= AGREEMENT
        )
        agree += ok
        print(f"  {xi:.1f}  {_fmt(a)}   {_fmt(nlp)}   {_fmt(ref)}   {'yes' if ok else 'NO'}")
    print(
        f"  agreement {agree}/{len(GRID_XIS)}; best ξ = {best.family.xi:.1f}, "
        f"A* = {best.peak_rad:.4f} rad ({math.degrees(best.peak_rad):.2f}°)"
    )
    print(
        f"  time: all 16 ξ by NLP + refinement {t_nlp:.1f} s; brute force (48 amplitudes × 5 "
        f"trials) {t_ref:.1f} s; protocol grid (12 amplitudes × 5 trials) {t_grid:.1f} s"
    )

    for name in FREE_FORMS:
        t0 = time.perf_counter()
        found = searcher.free_form(name, best)
        dt = time.perf_counter() - t0
        below = best.peak_rad - found.peak_rad
        print(
            f"  {name:<9} peak {found.peak_rad:.4f} rad, {below:.4f} rad "
            f"({math.degrees(below):.2f}°) below two-wave; rights {found.rights_in_rollout}; "
            f"fallback {found.fallback}; {dt:.1f} s"
        )

    limit = 0.2 * float(model.effort_limit.max())
    print(
        f"  quasi-static torque at the two-wave optimum: NLP branch "
        f"{max((np.abs(t).max() for t in best.nlp.torques), default=math.nan):.3f} N·m, every "
        f"trial's rest states {best.torque_peak_Nm.max():.3f} N·m; limit 1/5 stall = "
        f"{limit:.3f} N·m (A* under limits over the whole grid: benchmarks/torque.py)"
    )
    t0 = time.perf_counter()
    try:
        constrained = Searcher(model, 0.2).two_wave(best.family.xi)
        print(
            f"  with the 1/5-stall limit at ξ = {best.family.xi:.1f}: A* = "
            f"{constrained.peak_rad:.4f} rad, meets the limits {constrained.meets_limits}, "
            f"torque binds {constrained.torque_binds}; {time.perf_counter() - t0:.1f} s"
        )
    except SolverFailure as err:
        print(
            f"  with the 1/5-stall limit at ξ = {best.family.xi:.1f}: none ({err.status}); "
            f"{time.perf_counter() - t0:.1f} s"
        )


def main() -> None:
    """Run the benchmark for the limbless and the 11 cm robot."""
    print(
        f"optimize benchmark; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores "
        "(shared machine: other jobs may be running)"
    )
    for leg in (0.0, 0.11):
        bench_leg(leg)


if __name__ == "__main__":
    main()
