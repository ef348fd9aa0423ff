"""``landscape compute``: the whole quasi-static analysis of one robot and its summary.

:func:`compute` analyses the straight body (rest states, exact mountain pass with its grid
check and the roll-only barrier, U(γ) and the roll × pitch map) and the shapes along one gait
cycle (U(γ) and the barrier at each phase); :mod:`landscape.outputs` saves it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from landscape.barrier import (
    GaitBarriers,
    ShapeAnalysis,
    gait_analyses,
    gait_phases,
    straight,
)
from landscape.maps import EnergyMap, RollProfile, energy_map, roll_barrier, roll_grid, roll_profile
from landscape.rest import roll_pitch
from landscape.sphere import GridPass, grid_pass
from reduced.errors import InvalidValue
from reduced.gait import Gait
from reduced.model.limits import check_gait
from reduced.model.robot import RobotModel

ROLLS = 360  # roll samples of every U(γ)
GRID_POINTS = 40_000  # points of the sphere grid that checks the exact barrier


@dataclass
class LandscapeReport:
    """Everything ``landscape compute`` finds for one robot and gait.

    Attributes:
        model: The robot.
        gait: The gait analysed along one cycle.
        straight: Analysis of the straight body.
        straight_profile: U(γ) of the straight body, pitch relaxed.
        straight_map: U over roll × pitch of the straight body.
        roll_barrier_J: The straight body's roll-only barrier [J] (NaN without start/target).
        grid: The sphere-grid check of the straight barrier (``None`` without start/target).
        phases: Gait phases ωt [rad] (M,).
        shapes: Analyses along the gait, one per phase.
        profiles: U(γ) at each phase.
        barriers: Barrier versus phase.
    """

    model: RobotModel
    gait: Gait
    straight: ShapeAnalysis
    straight_profile: RollProfile
    straight_map: EnergyMap
    roll_barrier_J: float  # noqa: N815
    grid: GridPass | None
    phases: np.ndarray
    shapes: list[ShapeAnalysis]
    profiles: list[RollProfile]
    barriers: GaitBarriers

    def summary(self) -> dict[str, Any]:
        """The JSON summary (SI units; see the README for every field)."""
        st = self.straight
        b = st.barrier
        out_straight: dict[str, Any] = {
            "rest_states": [s.to_dict() for s in st.states],
            "barrier_J": _num(b.barrier_J),
            "barrier_mJ": _num(b.barrier_J * 1e3),
            "lift_m": _num(b.lift_m),
            "roll_barrier_J": _num(self.roll_barrier_J),
            "start": None if b.start is None else b.start.to_dict(),
            "target": None if b.target is None else b.target.to_dict(),
        }
        if b.start is not None and b.target is not None:
            g, p = roll_pitch(b.saddle_up, st.frame)
            out_straight["saddle"] = {
                "energy_J": b.saddle_J,
                "height_m": b.saddle_m,
                "roll_rad": float(g),
                "pitch_rad": float(p),
            }
        if self.grid is not None:
            out_straight["grid_check"] = {
                "points": self.grid.n_points,
                "barrier_J": self.grid.level_J - b.start.energy_J,
                "resolution_J": self.grid.resolution_J,
            }
        gb = self.barriers
        return {
            "mass_kg": self.model.total_mass,
            "leg_m": self.model.leg_length,
            "straight": out_straight,
            "gait": {
                "A_lat_rad": self.gait.A_lat,
                "A_vert_rad": self.gait.A_vert,
                "xi": self.gait.xi,
                "index_from": self.gait.index_from,
                "phase_index": self.gait.phase_index,
                "vertical_sign": self.gait.vertical_sign,
                "phases": len(self.phases),
                "min_barrier_J": _num(gb.min_barrier_J),
                "min_barrier_phase_rad": gb.min_phase_rad,
                "max_barrier_J": _num(float(np.max(gb.barrier_J))),
            },
        }


def _num(x: float) -> float | None:
    """JSON-safe number: +∞ (no upright rest state) becomes null."""
    return float(x) if math.isfinite(x) else None


def compute(
    model: RobotModel, gait: Gait, phases: int = 64, grid_points: int = GRID_POINTS
) -> LandscapeReport:
    """Analyse the straight body and ``phases`` shapes along one cycle of ``gait``."""
    if isinstance(phases, bool) or not isinstance(phases, int) or phases < 1:
        raise InvalidValue("phases", phases, "must be an integer ≥ 1")
    if phases > 4096:
        raise InvalidValue("phases", phases, "must be ≤ 4096")
    check_gait(model, gait, allow_overspeed=True)  # a frozen shape: its speed does not matter
    gamma = roll_grid(ROLLS)
    st = straight(model)
    profile = roll_profile(st.graph, st.frame, st.mass, gamma)
    b = st.barrier
    grid, roll_b = None, math.nan
    if b.start is not None and b.target is not None:
        grid = grid_pass(st.graph, st.mass, b.start.up, b.target.up, grid_points)
        roll_b = roll_barrier(
            st.graph, st.frame, st.mass, (b.start.roll_rad, b.start.energy_J), b.target.roll_rad
        )
    phase = gait_phases(phases)
    shapes = gait_analyses(model, gait, phase)
    profiles = [roll_profile(a.graph, a.frame, a.mass, gamma) for a in shapes]
    return LandscapeReport(
        model,
        gait,
        st,
        profile,
        energy_map(st.graph, st.frame, st.mass),
        roll_b,
        grid,
        phase,
        shapes,
        profiles,
        GaitBarriers.from_analyses(phase, shapes),
    )
