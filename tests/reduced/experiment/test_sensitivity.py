"""Sensitivity summaries against the baseline: A*, largest righting ξ, fractional cells, shifts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reduced.diagram.table import Diagram
from reduced.experiment.boundary import (
    a_star,
    boundary_shift,
    fractional_cells,
    max_righting_xi,
    on_grid,
    unmatched_xis,
    xi_shift,
)
from reduced.experiment.params import parse_param
from reduced.experiment.sensitivity import Entry, Sensitivity, variants
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel
from reduced.protocol import STANDARD, Grid

AMPS = np.array([0.1, 0.2, 0.3, 0.4])  # [rad]
XIS = np.array([0.0, 0.5, 1.0])


def _diagram(p: list[list[float]]) -> Diagram:
    """A one-leg diagram with P_sr[A][ξ] = p."""
    return Diagram(np.array([0.0]), AMPS, XIS, np.array([p], dtype=float))


BASE = _diagram([[0, 0, 0], [1, 0.4, 0], [1, 1, 0], [1, 1, 0]])
MOVED = _diagram([[0, 0, 0], [0, 0, 0], [0.6, 0, 0], [1, 1, 1]])


def test_summaries_of_one_diagram() -> None:
    """A* per ξ, the largest righting ξ and the fractional cells of a known diagram."""
    assert a_star(BASE) == {"0": 0.2, "0.5": 0.3, "1": None}
    assert max_righting_xi(BASE) == 0.5
    assert max_righting_xi(MOVED) == 1.0
    assert fractional_cells(BASE) == 1 and fractional_cells(MOVED) == 1


def test_shifts_count_grid_steps_and_none_where_a_side_has_no_boundary() -> None:
    """A*-index differences per ξ (None without a boundary), ξ shift in ξ steps; 0 on itself."""
    assert boundary_shift(MOVED, BASE) == [1, 1, None]
    assert xi_shift(MOVED, BASE) == 1
    assert boundary_shift(BASE, BASE) == [0, 0, None] and xi_shift(BASE, BASE) == 0
    assert unmatched_xis(MOVED, BASE) == 1 and unmatched_xis(BASE, BASE) == 0


def test_tornado_is_the_mean_absolute_shift_per_parameter_and_leg() -> None:
    """Mean |shift| over values and ξ, per leg label."""
    param = parse_param("legs.tilt=0.1,0.2")
    study = Sensitivity(
        [param],
        {"legs.tilt": 0.0},
        {0.0: BASE},
        [Entry("legs.tilt", 0.1, 0.0, MOVED), Entry("legs.tilt", 0.2, 0.0, BASE)],
        [],
        Grid(tuple(AMPS), tuple(XIS)),
    )
    assert study.tornado() == {"legs.tilt": {"0": pytest.approx(0.5)}}
    first = study.results()[0]
    assert first["shift_A_steps"] == {"0": 1, "0.5": 1, "1": None}
    assert first["shift_xi_steps"] == 1


def test_on_grid_places_a_sparse_diagram_on_the_whole_grid() -> None:
    """Cells not run are NaN, run cells keep their place (so shifts count whole-grid steps)."""
    sparse = Diagram(np.array([0.0]), AMPS[2:], XIS[:1], np.array([[[1.0], [1.0]]]))
    full = on_grid(sparse, Grid(tuple(AMPS), tuple(XIS)))
    assert full.p_sr.shape == (1, 4, 3)
    assert np.isnan(full.p_sr[0, :2]).all() and full.p_sr[0, 2, 0] == 1.0
    assert full.boundary(0) == [2, None, None]


def test_variants_skip_legs_on_the_limbless_robot_and_relabel_leg_length() -> None:
    """legs.* is not studied on leg 0; legs.length variants carry their own leg label."""
    robots = [(leg, RobotModel.from_morphology(Morphology.reference(leg))) for leg in (0, 11)]
    params = [parse_param("legs.length=0.09"), parse_param("perturbation_scale=2")]
    bases, todo, skipped = variants(params, robots, STANDARD)
    assert [b.leg_cm for b in bases] == [0, 11]
    assert skipped == [
        {"param": "legs.length", "leg_cm": 0, "reason": "limbless robot: it has no legs to change"}
    ]
    legs = [(v.param, v.leg_cm, v.label_cm) for v in todo]
    assert legs == [
        ("legs.length", 11, 9.0),
        ("perturbation_scale", 0, 0.0),
        ("perturbation_scale", 11, 11.0),
    ]
    assert math.isclose(todo[0].model.leg_length, 0.09)
