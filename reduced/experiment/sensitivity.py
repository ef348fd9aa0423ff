"""A sensitivity study of the behaviour diagram, for either side: what it runs and what it says.

A study takes parameters (:mod:`reduced.experiment.params`) and, for each value and each baseline
robot (one per leg length), the robot and protocol with that one parameter changed
(:func:`variants`). Each variant gives a one-leg :class:`~reduced.diagram.table.Diagram` on the
study's grid — predicted by ``landscape sensitivity``, simulated by ``validate sensitivity`` —
and is summarised against the **baseline** (the same robot and protocol, nothing changed):

- A*(ξ): the minimal righting amplitude per ξ [rad] (None where no amplitude rights);
- the largest ξ at which some amplitude rights (None when none does);
- the number of fractional cells (0 < P_sr < 1);
- the **boundary shift** per ξ: index of A*(ξ) of the value − index of A*(ξ) of the baseline,
  in grid steps of A (None where either has no A*; the ξ where exactly one has an A* are
  counted apart, ``unmatched_xis``); and the shift of the largest righting ξ, in grid steps
  of ξ.

The tornado figure is the mean |shift in A| per parameter over its values, ξ and (separately)
leg lengths. A value whose robot and protocol equal the baseline's is the baseline (its
diagram is not computed twice, and its shifts are 0).
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from reduced.diagram.table import MATCH_DIGITS, Diagram
from reduced.errors import InvalidValue
from reduced.experiment.params import (
    ANGLE_FIELDS,
    Param,
    Value,
    apply,
    format_value,
    label,
    reference_value,
)
from reduced.model.robot import RobotModel
from reduced.protocol import SUCCESS_P_SR, Grid, Protocol
from reduced.run.folder import writing

SENSITIVITY_CSV = "sensitivity.csv"
SENSITIVITY_JSON = "sensitivity.json"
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


def on_grid(diagram: Diagram, grid: Grid, index: int = 0) -> Diagram:
    """Leg ``index`` of ``diagram`` (:meth:`Diagram.select_index`) placed on the whole grid
    (cells it lacks are NaN; A and ξ matched to MATCH_DIGITS decimals)."""
    leg = diagram.select_index([index])
    amps, xis = np.array(grid.amplitudes), np.array(grid.xis)
    p = np.full((1, len(amps), len(xis)), np.nan)
    ia = {round(float(a), MATCH_DIGITS): j for j, a in enumerate(amps)}
    ix = {round(float(x), MATCH_DIGITS): k for k, x in enumerate(xis)}
    for j, a in enumerate(leg.amplitudes):
        for k, x in enumerate(leg.xis):
            jj, kk = ia.get(round(float(a), MATCH_DIGITS)), ix.get(round(float(x), MATCH_DIGITS))
            if jj is not None and kk is not None:
                p[0, jj, kk] = leg.p_sr[0, j, k]
    return Diagram(leg.legs_cm, amps, xis, p)


def max_righting_xi(diagram: Diagram) -> float | None:
    """The largest ξ at which some amplitude rights (P_sr ≥ SUCCESS_P_SR), or None."""
    index = _max_righting_index(diagram)
    return None if index is None else float(diagram.xis[index])


def _max_righting_index(diagram: Diagram) -> int | None:
    rights = (diagram.p_sr[0] >= SUCCESS_P_SR).any(axis=0)
    return int(np.nonzero(rights)[0][-1]) if rights.any() else None


def fractional_cells(diagram: Diagram) -> int:
    """The number of cells with 0 < P_sr < 1."""
    p = diagram.p_sr[0]
    return int(((p > 0) & (p < 1)).sum())


def a_star(diagram: Diagram) -> dict[str, float | None]:
    """A*(ξ) as ``{"<xi>": rad or None}``."""
    row = diagram.minimal_amplitudes()[0]
    pairs = zip(diagram.xis, row, strict=True)
    return {f"{x:g}": None if math.isnan(a) else float(a) for x, a in pairs}


def boundary_shift(diagram: Diagram, baseline: Diagram) -> list[int | None]:
    """Per ξ, A*-index of ``diagram`` − A*-index of ``baseline`` [grid steps of A]."""
    return [
        None if b is None or b0 is None else b - b0
        for b, b0 in zip(diagram.boundary(0), baseline.boundary(0), strict=True)
    ]


def xi_shift(diagram: Diagram, baseline: Diagram) -> int | None:
    """Shift of the largest righting ξ against the baseline [grid steps of ξ], or None."""
    k, k0 = _max_righting_index(diagram), _max_righting_index(baseline)
    return None if k is None or k0 is None else k - k0


def unmatched_xis(diagram: Diagram, baseline: Diagram) -> int:
    """The number of ξ at which exactly one of the two has an A* (one rights, the other not):
    a change the boundary shift cannot measure in steps."""
    return sum(
        (b is None) != (b0 is None)
        for b, b0 in zip(diagram.boundary(0), baseline.boundary(0), strict=True)
    )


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
        data = {**(extra or {}), **self.to_dict()}
        Path(path).write_text(json.dumps(data, indent=2) + "\n")


def write_outputs(study: Sensitivity, out: Path, extra: dict[str, Any]) -> dict[str, Any]:
    """Write the study's CSV, figures and JSON into ``out`` (``extra`` has the run's own
    fields, JSON-safe, and ``side``: predicted or simulated); the result as plain data."""
    from reduced.experiment.sensitivity_plots import plot_study

    files = [out / SENSITIVITY_CSV, out / SENSITIVITY_JSON]
    with writing(out):
        study.write_csv(files[0])
        files += plot_study(study, out, extra["side"])
        extra = {**extra, "files": [str(f) for f in files]}
        study.write_json(files[1], extra)
    return {**extra, **study.to_dict()}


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


def report_lines(result: dict[str, Any]) -> list[str]:
    """A study's result (:meth:`Sensitivity.to_dict` plus ``side``, ``elapsed_s``, ``files``)
    as the lines a person reads: per value and leg, the boundary against the baseline."""
    from reduced.model.units import format_angle

    lines = [f"{result['side']} sensitivity, {result['elapsed_s']:.1f} s; baseline:"]
    for b in result["baseline"]:
        first = next(iter(b["A_star"].items()))
        lines.append(
            f"  leg {b['leg_cm']:g} cm: largest righting ξ {_text(b['max_righting_xi'])}, "
            f"{b['fractional_cells']} fractional cells, A*(ξ = {first[0]}) {format_angle(first[1])}"
        )
    lines.append(
        "shift of A*(ξ) per ξ in grid steps of A (· = no A* on one side), and of the largest "
        "righting ξ in grid steps of ξ:"
    )
    for r in result["results"]:
        shifts = " ".join("·" if s is None else f"{s:+d}" for s in r["shift_A_steps"].values())
        value = _text(r["value"], name=r["param"])
        lines.append(
            f"  {r['param']} = {value}, leg {r['leg_cm']:g} cm: ξ-shift "
            f"{_text(r['shift_xi_steps'])}, {r['fractional_cells']} fractional, A-shift {shifts}"
        )
    for s in result["skipped"]:
        lines.append(f"  skipped {s['param']} on leg {s['leg_cm']:g} cm: {s['reason']}")
    tornado = result["tornado_mean_abs_shift_A_steps"]
    lines.append(
        "mean |A shift| per parameter [grid steps]: "
        + "; ".join(
            f"{name} " + ", ".join(f"leg {leg} cm {_text(v, '.2f')}" for leg, v in per.items())
            for name, per in tornado.items()
        )
    )
    lines.append("wrote " + ", ".join(result["files"]))
    return lines


def _text(value: object, fmt: str = "g", name: str = "") -> str:
    if value is None:
        return "none"
    if name in ANGLE_FIELDS and isinstance(value, float):
        return label(name, value)
    if isinstance(value, list):
        return "+".join(str(v) for v in value)
    return format(value, fmt) if isinstance(value, int | float) else str(value)
