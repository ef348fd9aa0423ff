"""A sensitivity study of the behaviour diagram, for either side: what it runs and what it says.

A study takes parameters (:mod:`reduced.experiment.params`) and, for each value and each baseline
robot (one per leg length), the robot and protocol with that one parameter changed
(:func:`variants`). Each variant gives a one-leg :class:`~reduced.diagram.table.Diagram` on the
study's grid — predicted by ``landscape sensitivity``, simulated by ``validate sensitivity`` —
and is summarised against the **baseline** (the same robot and protocol, nothing changed) by
the measures of :mod:`reduced.experiment.boundary`: A*(ξ), the largest righting ξ, the
fractional cells and the shifts of the boundary in grid steps. What a study writes and prints
is :mod:`reduced.experiment.sensitivity_report`.

The tornado figure is the mean |shift in A| per parameter over its values, ξ and (separately)
leg lengths. A value whose robot and protocol equal the baseline's is the baseline (its
diagram is not computed twice, and its shifts are 0).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from reduced.diagram.table import Diagram
from reduced.errors import InvalidValue
from reduced.experiment.boundary import (
    a_star,
    boundary_shift,
    fractional_cells,
    max_righting_xi,
    unmatched_xis,
    xi_shift,
)
from reduced.experiment.params import Param, Value, apply, format_value, reference_value
from reduced.model.robot import RobotModel
from reduced.protocol import Grid, Protocol
from reduced.run.files import write_json

CSV_HEADER = (
    "param",
    "value",
    "leg_cm",
    "xi",
    "A_star_rad",
    "baseline_A_star_rad",
    "shift_A_steps",
    "max_righting_xi",
    "shift_xi_steps",
    "fractional_cells",
)


@dataclass(frozen=True)
class Variant:
    """One robot and protocol of a study: a parameter at one value, on one baseline robot.

    Attributes:
        param: Parameter name ("" for the baseline itself).
        value: Its value (None for the baseline).
        leg_cm: Leg length label of the baseline robot [cm] the variant belongs to.
        label_cm: Leg length label of the variant's own robot [cm] (seeds its trials; differs
            from ``leg_cm`` only for ``legs.length``).
        model: The robot.
        protocol: The protocol.
        sim: Simulation settings (``validation.sim.SimConfig`` keyword arguments).
    """

    param: str
    value: Value
    leg_cm: float
    label_cm: float
    model: RobotModel
    protocol: Protocol
    sim: dict[str, Any] = field(default_factory=dict)

    def key(self) -> tuple:
        """What the variant's diagram depends on: equal keys, equal diagrams."""
        return (self.model.urdf, self.label_cm, self.protocol, tuple(sorted(self.sim.items())))


def variants(
    params: list[Param],
    robots: list[tuple[float, RobotModel]],
    protocol: Protocol,
    sim: dict[str, Any] | None = None,
) -> tuple[list[Variant], list[Variant], list[dict[str, Any]]]:
    """The baselines, the variants of every (parameter, value, robot), and what was skipped.

    ``legs.*`` parameters are skipped on a limbless robot (it has no legs to change); every
    value is applied (and so checked) before anything runs.

    Raises:
        InvalidMorphology: A value the morphology rejects.
        InvalidValue: No parameter, one named twice, a value the protocol rejects, or a
            morphology field on a URDF robot.
    """
    if not params:
        raise InvalidValue("--param", [], "give at least one parameter")
    if len({p.name for p in params}) != len(params):
        raise InvalidValue("--param", [p.name for p in params], "names a parameter twice")
    sim = dict(sim or {})
    bases = [Variant("", None, leg, leg, model, protocol, sim) for leg, model in robots]
    out: list[Variant] = []
    skipped: list[dict[str, Any]] = []
    for param in params:
        for base in bases:
            morph = base.model.morphology
            if param.name.startswith("legs.") and morph is not None and morph.legs.length == 0:
                reason = "limbless robot: it has no legs to change"
                skipped.append({"param": param.name, "leg_cm": base.leg_cm, "reason": reason})
                continue
            for value in param.values:
                new_morph, new_proto, new_sim = apply(param.name, value, morph, protocol, sim)
                model = base.model
                if new_morph is not None and new_morph != morph:
                    model = RobotModel.from_morphology(new_morph)
                label = model.leg_cm if model.morphology is not None else base.label_cm
                out.append(
                    Variant(param.name, value, base.leg_cm, label, model, new_proto, new_sim)
                )
    return bases, out, skipped


def json_value(value: Value) -> object:
    """A parameter value as JSON shows it (link sets as lists, every module as ``all``)."""
    if value is None:
        return "all"
    return list(value) if isinstance(value, tuple) else value


@dataclass
class Entry:
    """The diagram of one variant (one leg, on the study's grid).

    Attributes:
        param: Parameter name.
        value: Its value.
        leg_cm: The baseline robot's leg label [cm].
        diagram: The variant's diagram.
    """

    param: str
    value: Value
    leg_cm: float
    diagram: Diagram


@dataclass
class Sensitivity:
    """A finished study: the baselines and every variant's diagram.

    Attributes:
        params: The parameters, in the order given.
        references: The baseline's value of each parameter.
        baseline: Baseline diagram per leg label [cm].
        entries: The variants' diagrams, parameter-major, then leg, then value.
        skipped: ``{param, leg_cm, reason}`` of the (parameter, robot) pairs not studied.
        grid: The study's grid.
    """

    params: list[Param]
    references: dict[str, Value]
    baseline: dict[float, Diagram]
    entries: list[Entry]
    skipped: list[dict[str, Any]]
    grid: Grid

    def _summary(self, d: Diagram, base: Diagram | None) -> dict[str, Any]:
        out: dict[str, Any] = {
            "A_star": a_star(d),
            "max_righting_xi": max_righting_xi(d),
            "fractional_cells": fractional_cells(d),
        }
        if base is not None:
            out["shift_A_steps"] = dict(zip(a_star(d), boundary_shift(d, base), strict=True))
            out["shift_xi_steps"] = xi_shift(d, base)
            shifts = [abs(s) for s in boundary_shift(d, base) if s is not None]
            out["mean_abs_shift_A_steps"] = float(np.mean(shifts)) if shifts else None
            out["unmatched_xis"] = unmatched_xis(d, base)
        return out

    def results(self) -> list[dict[str, Any]]:
        """One record per (param, value, leg): value, leg_cm, A*, shifts (see the module)."""
        return [
            {
                "param": e.param,
                "value": json_value(e.value),
                "leg_cm": e.leg_cm,
                **self._summary(e.diagram, self.baseline[e.leg_cm]),
            }
            for e in self.entries
        ]

    def baselines(self) -> list[dict[str, Any]]:
        """One record per baseline robot: leg_cm, A*, largest righting ξ, fractional cells."""
        return [{"leg_cm": leg, **self._summary(d, None)} for leg, d in self.baseline.items()]

    def tornado(self) -> dict[str, dict[str, float | None]]:
        """Per parameter and leg label (``%g``): mean |shift in A| [grid steps] over its
        values and ξ (None where no shift is defined)."""
        out: dict[str, dict[str, float | None]] = {}
        for param in self.params:
            per_leg: dict[str, list[int]] = {}
            for e in self.entries:
                if e.param == param.name:
                    shifts = boundary_shift(e.diagram, self.baseline[e.leg_cm])
                    per_leg.setdefault(f"{e.leg_cm:g}", []).extend(
                        abs(s) for s in shifts if s is not None
                    )
            out[param.name] = {leg: float(np.mean(v)) if v else None for leg, v in per_leg.items()}
        return out

    def write_csv(self, path: str | Path) -> None:
        """One row per (param, value, leg, ξ), header :data:`CSV_HEADER` (empty = none)."""

        def text(v: object) -> str:
            return "" if v is None else repr(v) if isinstance(v, float) else str(v)

        with Path(path).open("w", newline="") as fh:
            out = csv.writer(fh)
            out.writerow(CSV_HEADER)
            for e, r in zip(self.entries, self.results(), strict=True):
                base = a_star(self.baseline[e.leg_cm])
                for x in r["A_star"]:
                    out.writerow(
                        [
                            e.param,
                            format_value(e.value),
                            f"{e.leg_cm:g}",
                            x,
                            text(r["A_star"][x]),
                            text(base[x]),
                            text(r["shift_A_steps"][x]),
                            text(r["max_righting_xi"]),
                            text(r["shift_xi_steps"]),
                            r["fractional_cells"],
                        ]
                    )

    def to_dict(self) -> dict[str, Any]:
        """Everything the study found, as plain data (``sensitivity.json``)."""
        return {
            "params": [
                {
                    "name": p.name,
                    "kind": p.kind,
                    "values": [json_value(v) for v in p.values],
                    "reference": json_value(self.references[p.name]),
                }
                for p in self.params
            ],
            "grid": {"A_rad": list(self.grid.amplitudes), "xi": list(self.grid.xis)},
            "baseline": self.baselines(),
            "results": self.results(),
            "tornado_mean_abs_shift_A_steps": self.tornado(),
            "skipped": self.skipped,
        }

    def write_json(self, path: str | Path, extra: dict[str, Any] | None = None) -> None:
        """Write :meth:`to_dict` (plus ``extra``) as indented JSON."""
        write_json(path, {**(extra or {}), **self.to_dict()})


def references(params: list[Param], bases: list[Variant]) -> dict[str, Value]:
    """The baseline's value of each parameter (of the first robot that has it)."""
    out: dict[str, Value] = {}
    for p in params:
        values = [reference_value(p.name, b.model.morphology, b.protocol, b.sim) for b in bases]
        legged = [v for b, v in zip(bases, values, strict=True) if _has_legs(b)]
        out[p.name] = (legged or values)[0] if p.name.startswith("legs.") else values[0]
    return out


def _has_legs(base: Variant) -> bool:
    morph = base.model.morphology
    return morph is not None and morph.legs.length > 0
