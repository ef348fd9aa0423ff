r"""Robustness margins of a cell, physics-free: the axes, the search, the phase jitter.

The **margin** of a cell along an axis is the most severe value of that perturbation at which
the cell's P_sr (the protocol's trials, :func:`reduced.protocol.p_sr`) is still
≥ :data:`~reduced.protocol.SUCCESS_P_SR`, every milder value evaluated righting too. Each side
evaluates a value its own way — PyBullet (:mod:`validation.simulated_margins`, every axis) and the
quasi-static rollout (:mod:`landscape.predicted_margins`, the axes it can express) — and both find
the margin by the one search here. Each axis (:data:`AXES`) is added on top of the protocol's
own seeded perturbations, and its mildest value is the plain cell, trial for trial:

- ``slope`` [deg]: the floor tilted about the body's axis (world +x, roll-wise, −y side
  downhill) — margin = the steepest tilt that rights (larger = more robust);
- ``slope-across`` [deg]: the floor tilted across it (about world +y, pitch-wise, tail
  downhill) — the same reading;
- ``roll`` [deg]: an initial roll offset added to the inverted start, in the sense of
  increasing γ — margin = the largest offset that rights;
- ``friction`` [μ]: the floor's nominal friction coefficient — margin = the *lowest* μ that
  rights (smaller = more robust);
- ``torque`` [fraction of stall]: the servos' torque limit, a sagging battery — margin = the
  *lowest* fraction that rights (smaller = more robust);
- ``phase`` [rad]: gait phase jitter of amplitude J: joint j's wave is shifted by a constant
  J·u_j for the whole trial, u_j uniform in [−1, 1] drawn from the trial's seed
  (:func:`jitter_offsets`, :class:`JitteredGait`; the draws do not depend on J) — margin =
  the largest J that rights.

**Search** (:func:`search`, driven by :func:`search_margin` for one cell and
:func:`search_margins` for many in lockstep). On the axis's grid (:meth:`Axis.grid`: its range
in steps of its resolution) the mildest value is evaluated first; if it does not right, there
is no margin. Else the most severe value; if it rights, the margin is that range end and
*censored* (the true one lies beyond). Else bisection between the two, assuming P_sr falls
monotonically with severity, until the righting and the failing value are one grid step
apart: the threshold then lies within one resolution of the margin, on its severe side. With
given values, exactly those are evaluated. Either way the evaluated points are checked: a pair
of neighbours (in severity) whose P_sr *rises* with the severity is reported as non-monotone.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Generator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from reduced.errors import InvalidValue
from reduced.gait import Gait
from reduced.protocol import SUCCESS_P_SR

JITTER_STREAM = 0x6A177E2  # second key of the jitter draws: independent of the perturbation's
RISE_TOL = 1e-9  # a P_sr rise smaller than this is not a non-monotone pair


@dataclass(frozen=True)
class Axis:
    """One perturbation axis: its unit, search range and what its margin means.

    Attributes:
        name: Axis name (``--axis``).
        unit: Unit of its values and margin, as printed.
        lo: Lower end of the search range [unit].
        hi: Upper end of the search range [unit].
        resolution: Grid step of the search [unit].
        severe: +1 when larger values are harder (the margin is the largest that rights),
            −1 when smaller ones are (the margin is the smallest that rights).
        domain: (lowest, highest) value accepted [unit]; ``open_low`` excludes the lowest.
        open_low: Whether the domain's lower end itself is refused.
        meaning: One line saying what the margin is.
    """

    name: str
    unit: str
    lo: float
    hi: float
    resolution: float
    severe: int
    domain: tuple[float, float]
    open_low: bool
    meaning: str

    def grid(self) -> np.ndarray:
        """The search grid, mildest value first: the range in steps of the resolution, the
        range's other end included (its last step may be shorter)."""
        n = math.ceil((self.hi - self.lo) / self.resolution - 1e-9)
        values = np.minimum(self.lo + self.resolution * np.arange(n + 1), self.hi)
        values = np.round(values, 12)
        return values if self.severe > 0 else values[::-1]

    def check(self, value: float) -> float:
        """``value`` if it lies in the axis's domain, else :class:`InvalidValue`."""
        low, high = self.domain
        below = value <= low if self.open_low else value < low
        if not math.isfinite(value) or below or value > high:
            lower = f"> {low:g}" if self.open_low else f"≥ {low:g}"
            bound = f"must be {lower}" if math.isinf(high) else f"must be {lower} and ≤ {high:g}"
            raise InvalidValue(f"--axis {self.name} value", value, f"{bound} [{self.unit}]")
        return float(value)

    def milder_first(self, values: Sequence[float]) -> list[float]:
        """``values`` sorted from the mildest to the most severe."""
        return sorted(values, key=lambda v: self.severe * v)


MAX_SLOPE_DEG = 45.0  # [deg] steepest floor tilt either side accepts
AXES = {
    a.name: a
    for a in (
        Axis("slope", "deg", 0.0, 30.0, 1.0, 1, (0.0, MAX_SLOPE_DEG), False,
             "steepest floor tilt about the body axis (its −y side downhill) that rights"),
        Axis("slope-across", "deg", 0.0, 30.0, 1.0, 1, (0.0, MAX_SLOPE_DEG), False,
             "steepest floor tilt across the body (its tail downhill) that rights"),
        Axis("roll", "deg", 0.0, 90.0, 2.0, 1, (0.0, 180.0), False,
             "largest initial roll offset that rights"),
        Axis("friction", "mu", 0.1, 1.0, 0.05, -1, (0.0, math.inf), True,
             "lowest floor friction coefficient that rights (smaller = more robust)"),
        Axis("torque", "fraction of stall", 0.3, 1.0, 0.05, -1, (0.0, 1.0), True,
             "lowest servo torque limit that rights (smaller = more robust)"),
        Axis("phase", "rad", 0.0, 1.5, 0.05, 1, (0.0, math.pi), False,
             "largest phase jitter J that rights (joint j shifted by J·u_j, u_j in ±1 seeded)"),
    )
}  # fmt: skip


def describe(axes: Sequence[Axis]) -> str:
    """One line per axis for a ``--help``: name, unit, range, step and what the margin is."""
    return "; ".join(
        f"{a.name} [{a.unit}] {a.lo:g} … {a.hi:g} step {a.resolution:g}: {a.meaning}" for a in axes
    )


SLOPES = ("slope", "slope-across")  # the axes that tilt the floor


def floor_tilt(axis: str, value: float) -> tuple[float, float]:
    """The floor tilt (``floor_roll``, ``floor_pitch``) [rad] of a value [deg] of a slope
    axis (:data:`SLOPES`): ``slope`` tilts it about the body axis, ``slope-across`` across it
    (:mod:`reduced.model.floor`); both sides set their floor by it."""
    angle = math.radians(value)
    return (angle, 0.0) if axis == "slope" else (0.0, angle)


def axis_named(name: str) -> Axis:
    """The axis called ``name``, else :class:`InvalidValue`."""
    if name not in AXES:
        raise InvalidValue("--axis", name, f"must be one of {', '.join(AXES)}")
    return AXES[name]


@dataclass
class Evaluation:
    """P_sr of a cell at one value of the axis.

    Attributes:
        value: The axis value [the axis's unit].
        p_sr: P_sr over all the trials, an invalid one counting 0 rolls (what the margin uses).
        p_sr_valid: P_sr over the valid trials only, as in the diagram (NaN when none is).
        trials: Trials run.
        valid_trials: Trials that count (validation.health in PyBullet; within the torque
            limit in the rollout).
        rolls_per_cycle: Per trial, trial 0 first (NaN when invalid).
    """

    value: float
    p_sr: float
    p_sr_valid: float
    trials: int
    valid_trials: int
    rolls_per_cycle: list[float] = field(default_factory=list)

    def rights(self) -> bool:
        """Whether the cell is in the righting class at this value."""
        return bool(self.p_sr >= SUCCESS_P_SR)


@dataclass
class Margin:
    """The margin of one cell along one axis and the evaluations behind it.

    Attributes:
        axis: The axis.
        evaluated: The evaluations, in ascending value.
        margin: The most severe value that rights with every milder evaluated one
            [axis unit]; ``None`` when the mildest evaluated value does not right.
        censored: True when even the most severe evaluated value rights (the margin is at
            least that).
        resolution: The search's grid step [axis unit]; ``None`` for given values.
        non_monotone: (milder, more severe) neighbouring values whose P_sr rises.
    """

    axis: Axis
    evaluated: list[Evaluation]
    margin: float | None
    censored: bool
    resolution: float | None
    non_monotone: list[tuple[float, float]]

    def to_dict(self) -> dict[str, Any]:
        """Plain data (the JSON of ``validate robustness`` and ``landscape robustness``)."""
        return {
            "axis": self.axis.name,
            "unit": self.axis.unit,
            "meaning": self.axis.meaning,
            "margin": self.margin,
            "censored": self.censored,
            "resolution": self.resolution,
            "range": [self.axis.lo, self.axis.hi],
            "evaluated": [
                {
                    "value": e.value,
                    "p_sr": e.p_sr,
                    "p_sr_valid": e.p_sr_valid,
                    "trials": e.trials,
                    "valid_trials": e.valid_trials,
                    "rights": e.rights(),
                    "rolls_per_cycle": e.rolls_per_cycle,
                }
                for e in self.evaluated
            ],
            "non_monotone": [{"milder": a, "severer": b} for a, b in self.non_monotone],
        }


def margin_of(axis: Axis, evaluated: list[Evaluation], resolution: float | None) -> Margin:
    """The margin among ``evaluated`` and its non-monotone neighbours (see the module
    docstring)."""
    by_value = {e.value: e for e in evaluated}
    order = [by_value[v] for v in axis.milder_first(list(by_value))]
    margin = None
    for e in order:
        if not e.rights():
            break
        margin = e.value
    rises = [
        (a.value, b.value)
        for a, b in itertools.pairwise(order)
        if b.p_sr > a.p_sr + RISE_TOL  # NaN compares false: an invalid point is no evidence
    ]
    censored = margin is not None and margin == order[-1].value
    ascending = sorted(by_value.values(), key=lambda e: e.value)
    return Margin(axis, ascending, margin, censored, resolution, rises)


def search(
    axis: Axis, values: Sequence[float] | None = None
) -> Generator[list[float], list[Evaluation], Margin]:
    """The margin search as a generator: it yields the values [axis unit] it needs next, is
    sent their evaluations (same order) and returns the :class:`Margin` — bisection on
    :meth:`Axis.grid`, or exactly ``values`` (each checked against the axis's domain, all at
    once) when given. :func:`search_margin` drives one, :func:`search_margins` many in
    lockstep."""
    if values is not None:
        checked = [axis.check(float(v)) for v in values]
        if not checked:
            raise InvalidValue("--values", values, "must not be empty")
        evaluated = yield sorted(set(checked))
        return margin_of(axis, evaluated, None)
    grid = axis.grid()
    done: dict[int, Evaluation] = {}
    good, bad = 0, len(grid) - 1
    (done[good],) = yield [float(grid[good])]
    if done[good].rights():
        if bad not in done:
            (done[bad],) = yield [float(grid[bad])]
        if not done[bad].rights():
            while bad - good > 1:
                mid = (good + bad) // 2
                (done[mid],) = yield [float(grid[mid])]
                if done[mid].rights():
                    good = mid
                else:
                    bad = mid
    return margin_of(axis, list(done.values()), axis.resolution)


def search_margin(
    axis: Axis, evaluate: Callable[[float], Evaluation], values: Sequence[float] | None = None
) -> Margin:
    """The margin along ``axis`` from ``evaluate(value)``, one value at a time (:func:`search`)."""
    return search_margins(axis, lambda asked: [evaluate(v) for _, v in asked], 1, values)[0]


def search_margins(
    axis: Axis,
    evaluate: Callable[[list[tuple[int, float]]], list[Evaluation]],
    n: int,
    values: Sequence[float] | None = None,
) -> list[Margin]:
    """The margins of ``n`` searches along ``axis`` (cells, say) run in lockstep.

    Each round, ``evaluate`` gets every value the unfinished searches need next as
    (search index, value [axis unit]) pairs and returns their evaluations in that order, so a
    side that evaluates many values at once (the quasi-static rollout) does each round in one
    batch. Search i's margin is the one :func:`search_margin` gives with the same evaluations.
    """
    searches = [search(axis, values) for _ in range(n)]
    asked = {i: next(s) for i, s in enumerate(searches)}
    margins: dict[int, Margin] = {}
    while asked:
        pairs = [(i, v) for i, vs in asked.items() for v in vs]
        results = iter(evaluate(pairs))
        evaluations = {i: [next(results) for _ in vs] for i, vs in asked.items()}
        asked = {}
        for i, found in evaluations.items():
            try:
                asked[i] = searches[i].send(found)
            except StopIteration as stop:
                margins[i] = stop.value
    return [margins[i] for i in range(n)]


# ---- the phase jitter ----------------------------------------------------------------------
def jitter_offsets(seed: int, n_joints: int, amplitude: float) -> tuple[float, ...]:
    """Per-joint phase offsets J·u_j [rad] of a trial: u_j uniform in [−1, 1] from ``seed`` and
    :data:`JITTER_STREAM` (the same u for every amplitude J = ``amplitude`` [rad])."""
    u = np.random.default_rng([int(seed), JITTER_STREAM]).uniform(-1.0, 1.0, n_joints)
    return tuple(float(x) for x in amplitude * u)


@dataclass(frozen=True)
class JitteredGait(Gait):
    """The two-wave gait with a constant phase offset per joint.

    Attributes:
        offsets: Phase offset added to each joint's wave argument [rad] (one per joint).
    """

    offsets: tuple[float, ...] = ()

    def _argument(self, phase: np.ndarray | float, roles: Sequence[str]) -> tuple:
        arg, is_lat = super()._argument(phase, roles)
        return arg + np.asarray(self.offsets, dtype=float)[None, :], is_lat
