"""From a robot description to "which waves right it": barrier, rollout and a small diagram.

Run: ``python examples/quickstart.py`` (takes a few seconds).
"""

from __future__ import annotations

import math

from landscape import gait_barriers, predict_diagram, straight
from landscape.rollout import rollout
from reduced import STANDARD, Cell, Gait, Grid, Morphology, RobotModel


def main() -> None:
    """Print the straight-body barrier, one rollout and A*(ξ) on a coarse grid for 11 cm legs."""
    model = RobotModel.from_morphology(Morphology.reference(leg_cm=11.0))
    print(f"robot: {model.total_mass * 1e3:.1f} g, body length {model.body_length * 1e3:.0f} mm")

    barrier = straight(model).barrier
    print(
        f"straight barrier inverted → upright: {barrier.barrier_J * 1e3:.1f} mJ "
        f"(CoM lift {barrier.lift_m * 1e3:.1f} mm)"
    )

    gait = Gait.two_wave(math.pi / 4, xi=0.3)
    scan = gait_barriers(model, gait, phases=64)
    print(
        f"A = π/4, ξ = 0.3: lowest barrier along the cycle {scan.min_barrier_J * 1e3:.1f} mJ "
        f"at ωt = {scan.min_phase_rad:.2f} rad"
    )

    trial_0 = STANDARD.perturbations(Cell.two_wave(11.0, gait.A_lat, gait.xi))[0]
    run = rollout(model, gait, perturbation=trial_0)
    print(
        f"quasi-static rollout: {run.count.rolls_per_cycle:+.2f} rolls per cycle, "
        f"rights: {run.rights()}"
    )

    grid = Grid(amplitudes=(math.pi / 8, math.pi / 6, math.pi / 4), xis=(0.0, 0.5, 1.0))
    diagram = predict_diagram([(11.0, model)], grid, STANDARD)
    for xi, a_star in diagram.a_star()["11"].items():
        shown = "none" if a_star is None else f"{a_star:.4f} rad ({math.degrees(a_star):.1f}°)"
        print(f"A*(ξ = {xi}) = {shown}")


if __name__ == "__main__":
    main()
