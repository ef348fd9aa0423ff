"""The margin search on hand-made P_sr curves, physics-free, and the seeded phase jitter."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reduced.errors import InvalidValue
from reduced.experiment.robustness import (
    AXES,
    Evaluation,
    jitter_offsets,
    search_margin,
    search_margins,
)


def _fake(axis_name: str, p_of: object, calls: list[float]) -> object:
    """An evaluator of the hand-made P_sr ``p_of(value)`` that records the values asked."""

    def evaluate(value: float) -> Evaluation:
        calls.append(value)
        p = float(p_of(value))
        return Evaluation(value, p, p, 5, 5, [p] * 5)

    return evaluate


# ---- the search, physics-free -----------------------------------------------------------------
@pytest.mark.parametrize("name", list(AXES))
@pytest.mark.parametrize("where", [0.13, 0.5, 0.71, 0.97])
def test_bisection_brackets_a_step_threshold(name: str, where: float) -> None:
    """With P_sr = 1 up to a threshold and 0 beyond (in severity), the bisection's margin is the
    last grid value before it: the threshold lies within one resolution on its severe side, in
    at most ⌈log2 n⌉ + 2 evaluations, none of them non-monotone."""
    axis = AXES[name]
    threshold = axis.lo + where * (axis.hi - axis.lo)
    severity = axis.severe
    calls: list[float] = []
    result = search_margin(axis, _fake(name, lambda v: severity * (threshold - v) >= 0, calls))
    assert result.margin is not None and not result.censored
    beyond = severity * (threshold - result.margin)
    assert 0.0 <= beyond < axis.resolution + 1e-9
    assert len(calls) <= math.ceil(math.log2(len(axis.grid()))) + 2
    assert result.resolution == axis.resolution
    assert result.non_monotone == []


@pytest.mark.parametrize("name", ["slope", "torque"])
def test_margins_are_monotone_in_the_perturbation(name: str) -> None:
    """A cell whose smooth P_sr falls off earlier in severity has a margin no larger (in
    severity): margins order like the hand-made P_sr curves they come from."""
    axis = AXES[name]
    mild, severe = axis.grid()[0], axis.grid()[-1]
    margins = []
    for where in np.linspace(0.1, 0.9, 9):  # the fall-off moves from mild to severe
        centre = mild + where * (severe - mild)
        width = 0.05 * (axis.hi - axis.lo)
        curve = lambda v, c=centre, w=width: 1.0 / (1.0 + math.exp(axis.severe * (v - c) / w))  # noqa: E731
        margins.append(search_margin(axis, _fake(name, curve, [])).margin)
    severities = [axis.severe * m for m in margins]
    assert severities == sorted(severities)
    assert len(set(severities)) > 5


def test_whole_range_righting_is_censored_and_failing_start_has_no_margin() -> None:
    """Righting over the whole range gives the range end, marked censored; a cell that does not
    right at the mildest value has no margin and costs one evaluation."""
    axis = AXES["slope"]
    assert search_margin(axis, _fake("slope", lambda v: 1.0, [])).margin == axis.hi
    assert search_margin(axis, _fake("slope", lambda v: 1.0, [])).censored
    calls: list[float] = []
    none = search_margin(axis, _fake("slope", lambda v: 0.2, calls))
    assert none.margin is None and not none.censored and calls == [axis.lo]


def test_given_values_report_non_monotone_pairs() -> None:
    """Among given values the margin stops at the first failing one in severity, and a P_sr that
    rises with the severity is reported as a (milder, severer) pair."""
    table = {0.0: 1.0, 5.0: 0.8, 10.0: 0.2, 20.0: 0.7}
    result = search_margin(AXES["slope"], _fake("slope", table.__getitem__, []), [20, 0, 10, 5])
    assert result.margin == 5.0
    assert result.non_monotone == [(10.0, 20.0)]
    assert [e.value for e in result.evaluated] == [0.0, 5.0, 10.0, 20.0]
    assert result.resolution is None


@pytest.mark.parametrize(
    ("name", "value"),
    [("slope", 45.5), ("slope-across", 60.0), ("friction", 0.0), ("friction", -0.1),
     ("torque", 0.0), ("torque", 1.01), ("phase", -0.1), ("roll", math.nan)],
)  # fmt: skip
def test_values_outside_an_axis_are_refused(name: str, value: float) -> None:
    """A slope beyond 45°, μ ≤ 0, a torque fraction ≤ 0 or > 1 (and the like) raise InvalidValue
    carrying the value, before anything is evaluated."""
    calls: list[float] = []
    with pytest.raises(InvalidValue) as err:
        search_margin(AXES[name], _fake(name, lambda v: 1.0, calls), [value])
    assert calls == []
    assert err.value.value == value or math.isnan(value)


def test_jitter_scales_one_draw_per_trial() -> None:
    """The phase jitter of a trial is one seeded draw in ±J per joint, scaled by J: zero at
    J = 0, the same direction at every J, and another draw for another seed."""
    half, full = jitter_offsets(7, 19, 0.5), jitter_offsets(7, 19, 1.0)
    np.testing.assert_allclose(np.asarray(full), 2 * np.asarray(half), rtol=1e-12)
    assert max(abs(x) for x in full) <= 1.0 and max(abs(x) for x in full) > 0.5
    assert jitter_offsets(7, 19, 0.0) == (0.0,) * 19
    assert jitter_offsets(8, 19, 1.0) != full


@pytest.mark.parametrize("values", [None, [0.0, 10.0, 20.0, 30.0]])
def test_lockstep_searches_match_one_at_a_time(values: list[float] | None) -> None:
    """Searches run in lockstep find, cell for cell, the margins and evaluations of the
    searches run one at a time, each round asking every unfinished search's values at once."""
    axis = AXES["slope"]
    thresholds = [3.0, 17.5, 29.0, -1.0, 40.0]  # a failing start, a censored end among them

    def curve(i: int, v: float) -> float:
        return 1.0 if v <= thresholds[i] else 0.0

    single = [search_margin(axis, _fake("slope", lambda v, i=i: curve(i, v), []), values)
              for i in range(len(thresholds))]  # fmt: skip
    rounds: list[list[tuple[int, float]]] = []

    def evaluate(asked: list[tuple[int, float]]) -> list[Evaluation]:
        rounds.append(asked)
        return [Evaluation(v, curve(i, v), curve(i, v), 5, 5) for i, v in asked]

    together = search_margins(axis, evaluate, len(thresholds), values)
    assert [m.margin for m in together] == [m.margin for m in single]
    assert [m.censored for m in together] == [m.censored for m in single]
    for a, b in zip(together, single, strict=True):
        assert [e.value for e in a.evaluated] == [e.value for e in b.evaluated]
    longest = max(len(m.evaluated) for m in single)
    assert len(rounds) == (1 if values is not None else longest)
    assert len(rounds[0]) == len(thresholds) * (1 if values is None else len(values))


def test_slope_axes_tilt_the_floor_as_their_meanings_say() -> None:
    """``slope`` tilts the floor about the body axis (its −y side downhill), ``slope-across``
    across it (the tail, +x, downhill), by the value in degrees."""
    from reduced.experiment.robustness import SLOPES, floor_tilt
    from reduced.model.floor import gravity_direction

    assert SLOPES == ("slope", "slope-across")
    assert floor_tilt("slope", 10.0) == (math.radians(10.0), 0.0)
    assert floor_tilt("slope-across", 10.0) == (0.0, math.radians(10.0))
    down_roll = gravity_direction(*floor_tilt("slope", 10.0))
    down_pitch = gravity_direction(*floor_tilt("slope-across", 10.0))
    assert down_roll[1] < 0.0 and down_roll[0] == 0.0
    assert down_pitch[0] > 0.0 and down_pitch[1] == 0.0
