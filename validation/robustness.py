r"""Robustness margins of a cell: how far one perturbation may go before the cell stops righting.

The **margin** of a cell along an axis is the most severe value of that perturbation at which
the cell's P_sr (the protocol's trials, :func:`reduced.protocol.p_sr`) is still
≥ :data:`~reduced.protocol.SUCCESS_P_SR`, every milder value evaluated righting too. Here a
trial that the health check invalidates counts as *not righting* (0 rolls) instead of being
left out as in the diagram: the perturbations' own failure modes are such states — a body
tumbling down a slope faster than 3 m/s is ``runaway``, servos too weak to follow the gait are
``tracking`` — and leaving them out would rest the margin on the few trials that survived.
The diagram's P_sr over the valid trials is reported beside it (``p_sr_valid``). Each axis
(:data:`AXES`) is added on top of the protocol's own seeded perturbations, and its mildest value
is the plain cell, trial for trial (same seeds, same rolls):

- ``slope`` [deg]: the floor tilted about the body's axis (world +x, roll-wise, −y side
  downhill) — margin = the steepest tilt that rights (larger = more robust);
- ``slope-across`` [deg]: the floor tilted across it (about world +y, pitch-wise, tail
  downhill) — the same reading;
- ``roll`` [deg]: an initial roll offset added to the inverted start, in the sense of
  increasing γ — margin = the largest offset that rights;
- ``friction`` [μ]: the floor's nominal friction coefficient (each trial still scales it by
  the protocol's 1 ± 10 %) — margin = the *lowest* μ that rights (smaller = more robust);
- ``torque`` [fraction of stall]: the servos' torque limit, a sagging battery — margin = the
  *lowest* fraction that rights (smaller = more robust);
- ``phase`` [rad]: gait phase jitter of amplitude J: joint j's wave is shifted by a constant
  J·u_j for the whole trial, u_j uniform in [−1, 1] drawn from the trial's seed
  (:func:`jitter_offsets`; the draws do not depend on J) — margin = the largest J that rights.

The slopes tilt gravity rather than the plane (:func:`validation.sim.gravity`).

**Search** (:func:`search_margin`, physics-free: it calls an evaluator of one value). On the
axis's grid (:meth:`Axis.grid`: its range in steps of its resolution) the mildest value is
evaluated first; if it does not right, there is no margin. Else the most severe value; if it
rights, the margin is that range end and *censored* (the true one lies beyond). Else bisection
between the two, assuming P_sr falls monotonically with severity, until the righting and the
failing value are one grid step apart: the threshold then lies within one resolution of the
margin, on its severe side. With given values, exactly those are evaluated. Either way the
evaluated points are checked: a pair of neighbours (in severity) whose P_sr *rises* with the
severity is reported as non-monotone.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from reduced.engine import Engine, LocalEngine
from reduced.errors import InvalidValue
from reduced.gait import Gait
from reduced.model import RobotModel
from reduced.protocol import SUCCESS_P_SR, Cell, Perturbation, Protocol, p_sr
from validation.sim import MAX_FLOOR_TILT, SimConfig
from validation.store import cell_p_sr
from validation.sweep import TrialJob, cell_jobs, run_job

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


MAX_SLOPE_DEG = math.degrees(MAX_FLOOR_TILT)  # [deg]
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
        valid_trials: Trials that count (validation.health).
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
        """Plain data (the JSON of ``validate robustness``)."""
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


def search_margin(
    axis: Axis, evaluate: Callable[[float], Evaluation], values: Sequence[float] | None = None
) -> Margin:
    """The margin along ``axis`` from ``evaluate(value)``: bisection on :meth:`Axis.grid`, or
    exactly ``values`` (each checked against the axis's domain) when given."""
    if values is not None:
        checked = [axis.check(float(v)) for v in values]
        if not checked:
            raise InvalidValue("--values", values, "must not be empty")
        return margin_of(axis, [evaluate(v) for v in sorted(set(checked))], None)
    grid = axis.grid()
    done: dict[int, Evaluation] = {}

    def at(k: int) -> Evaluation:
        if k not in done:
            done[k] = evaluate(float(grid[k]))
        return done[k]

    good, bad = 0, len(grid) - 1
    if at(good).rights() and not at(bad).rights():
        while bad - good > 1:
            mid = (good + bad) // 2
            if at(mid).rights():
                good = mid
            else:
                bad = mid
    return margin_of(axis, list(done.values()), axis.resolution)


# ---- the PyBullet evaluation of one value ----------------------------------------------------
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


@dataclass(frozen=True)
class AxisJob(TrialJob):
    """A protocol trial with an extra initial roll and a phase jitter (the floor tilt, friction
    and torque fraction travel in ``config``).

    Attributes:
        roll_extra: Roll added to the trial's seeded roll offset [rad].
        phase_jitter: Jitter amplitude J of :func:`jitter_offsets` [rad].
    """

    roll_extra: float = 0.0  # [rad]
    phase_jitter: float = 0.0  # [rad]

    def gait(self) -> JitteredGait:
        """The cell's gait with the trial's per-joint phase offsets."""
        base = super().gait()
        offsets = jitter_offsets(self.seed, len(self.roles), self.phase_jitter)
        return JitteredGait(
            **{f.name: getattr(base, f.name) for f in fields(base)}, offsets=offsets
        )

    def perturbation(self) -> Perturbation:
        """The trial's seeded perturbation, its roll offset increased by ``roll_extra``."""
        pert = super().perturbation()
        return replace(pert, roll_offset=pert.roll_offset + self.roll_extra)


def axis_jobs(
    model: RobotModel, cell: Cell, proto: Protocol, config: SimConfig, axis: Axis, value: float
) -> list[AxisJob]:
    """The protocol's trials of ``cell`` with the axis at ``value`` [axis unit]."""
    value = axis.check(value)
    extra: dict[str, float] = {}
    if axis.name == "slope":
        config = replace(config, floor_roll=math.radians(value))
    elif axis.name == "slope-across":
        config = replace(config, floor_pitch=math.radians(value))
    elif axis.name == "friction":
        config = replace(config, friction=value)
    elif axis.name == "torque":
        config = replace(config, torque_fraction=value)
    elif axis.name == "roll":
        extra["roll_extra"] = math.radians(value)
    else:
        extra["phase_jitter"] = value
    base = cell_jobs(model, cell, proto, config)
    return [AxisJob(**{f.name: getattr(j, f.name) for f in fields(j)}, **extra) for j in base]


def evaluate_value(
    model: RobotModel,
    cell: Cell,
    proto: Protocol,
    config: SimConfig,
    axis: Axis,
    value: float,
    engine: Engine | None = None,
) -> Evaluation:
    """Run the cell's trials with the axis at ``value`` [axis unit]; their P_sr."""
    jobs = axis_jobs(model, cell, proto, config, axis, value)
    rows = sorted((engine or LocalEngine(1)).map_unordered(run_job, jobs), key=lambda r: r.trial)
    return Evaluation(
        value=float(value),
        p_sr=p_sr([r.rolls_per_cycle if r.valid else 0.0 for r in rows]),
        p_sr_valid=cell_p_sr(rows),
        trials=len(rows),
        valid_trials=sum(r.valid for r in rows),
        rolls_per_cycle=[r.rolls_per_cycle if r.valid else math.nan for r in rows],
    )


def cell_margin(
    model: RobotModel,
    cell: Cell,
    proto: Protocol,
    config: SimConfig,
    axis: Axis,
    values: Sequence[float] | None = None,
    engine: Engine | None = None,
    on_value: Callable[[Evaluation], None] | None = None,
) -> Margin:
    """The margin of ``cell`` along ``axis`` in PyBullet (:func:`search_margin`).

    Args:
        model: The robot (labelled ``cell.leg_cm``).
        cell: The cell; its gait must be within the robot's limits.
        proto: Trials, cycles, seed, perturbation size, period and conventions.
        config: Simulation settings the axis modifies.
        axis: The axis.
        values: Exactly these values [axis unit] instead of the bisection.
        engine: Executor of each value's trials (default: serial).
        on_value: Called with each evaluation as it is done (progress).
    """

    def evaluate(value: float) -> Evaluation:
        result = evaluate_value(model, cell, proto, config, axis, value, engine)
        if on_value is not None:
            on_value(result)
        return result

    return search_margin(axis, evaluate, values)
