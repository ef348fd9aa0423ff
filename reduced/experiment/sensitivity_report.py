"""What both sides write of a sensitivity study: its CSV, JSON and figures, and its printout.

``landscape sensitivity`` and ``validate sensitivity`` write the same files into their
folder (:func:`write_outputs`: :data:`SENSITIVITY_CSV`, :data:`SENSITIVITY_JSON` and the
figures of :mod:`reduced.experiment.sensitivity_plots`) and print the same lines
(:func:`report_lines`).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from reduced.experiment.params import ANGLE_FIELDS, label
from reduced.run.folder import writing
from reduced.schema import Custom, ListOf, MapOf, Maybe, Number, Table, Text, read_json

if TYPE_CHECKING:  # the study imports this module: only its type is needed here
    from reduced.experiment.sensitivity import Sensitivity
    from reduced.protocol import Protocol

SENSITIVITY_CSV = "sensitivity.csv"
SENSITIVITY_JSON = "sensitivity.json"
_A_STAR = MapOf(Maybe(Number(ge=0, unit="rad")))  # A*(ξ) by ξ (%g), None where none rights
STUDY_FILE = Table(  # what is read back of a sensitivity.json (validate sensitivity --boundary)
    {
        "baseline": ListOf(Table({"leg_cm": Number(ge=0), "A_star": _A_STAR}, extra="keep")),
        "results": ListOf(
            Table(
                {"param": Text(), "value": Custom(lambda v: v, "any"), "leg_cm": Number(ge=0),
                 "A_star": _A_STAR},
                extra="keep",
            )
        ),
    },
    extra="keep",
)  # fmt: skip


def read_study(folder: str | Path) -> dict[str, Any]:
    """The ``sensitivity.json`` a study wrote into ``folder``, checked (:data:`STUDY_FILE`)."""
    return read_json(Path(folder) / SENSITIVITY_JSON, STUDY_FILE)


def write_outputs(
    study: Sensitivity,
    out: Path,
    *,
    side: str,
    robot: str | None,
    protocol: Protocol,
    started: float,
    **fields: object,
) -> dict[str, Any]:
    """Write the study's CSV, figures and JSON into ``out``; the result as plain data: the
    ``side`` (predicted or simulated), the robot (``robot``: its file, None for the reference
    robot), the protocol, the side's own ``fields`` and the time since ``started``
    (:func:`time.perf_counter`) [s], then the study's own data."""
    from reduced.experiment.sensitivity_plots import plot_study

    extra = {
        "side": side,
        "robot": "reference" if robot is None else str(robot),
        "protocol": protocol.constants(),
        **fields,
        "elapsed_s": time.perf_counter() - started,
    }
    files = [out / SENSITIVITY_CSV, out / SENSITIVITY_JSON]
    with writing(out):
        study.write_csv(files[0])
        files += plot_study(study, out, side)
        extra = {**extra, "files": [str(f) for f in files]}
        study.write_json(files[1], extra)
    return {**extra, **study.to_dict()}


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
