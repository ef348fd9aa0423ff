"""The quasi-static sensitivity study: one predicted diagram per (parameter, value, robot).

Every variant of :func:`reduced.experiment.sensitivity.variants` is predicted by
:func:`landscape.diagram.predict_diagram` on the study's grid and protocol. What can be shared
is: the baseline is predicted once for all parameters, a variant equal to the baseline (or to
another variant: same robot description, leg label and protocol) is not predicted again, and
all robots that share a protocol go to the engine as one batch, so its workers stay busy
across values instead of waiting at the end of each diagram.
"""

from __future__ import annotations

from collections.abc import Callable

from landscape.diagram import predict_diagram
from landscape.rollout import STEPS_PER_CYCLE
from reduced.diagram.table import Diagram
from reduced.errors import InvalidValue
from reduced.experiment.params import Param
from reduced.experiment.sensitivity import Entry, Sensitivity, Variant, references, variants
from reduced.model.limits import check_amplitudes
from reduced.model.robot import RobotModel
from reduced.protocol import FULL_GRID, STANDARD, Grid, Protocol
from reduced.run.engine import Engine

Progress = Callable[[int, int], None]


def check_quasi_static(params: list[Param]) -> None:
    """Raise InvalidValue for a parameter the quasi-static rollout does not depend on."""
    for param in params:
        reason = param.quasi_static()
        if reason is not None:
            raise InvalidValue("--param", param.name, reason)


def plan(
    params: list[Param],
    robots: list[tuple[float, RobotModel]],
    grid: Grid = FULL_GRID,
    protocol: Protocol = STANDARD,
) -> tuple[list[Variant], list[Variant], list[dict]]:
    """The study's baselines, variants and skipped pairs, every value checked (nothing run)."""
    check_quasi_static(params)
    bases, todo, skipped = variants(params, robots, protocol)
    for v in [*bases, *todo]:
        check_amplitudes(v.model, grid.amplitudes, "--amplitudes")
    return bases, todo, skipped


def predict_sensitivity(
    params: list[Param],
    robots: list[tuple[float, RobotModel]],
    grid: Grid = FULL_GRID,
    protocol: Protocol = STANDARD,
    engine: Engine | None = None,
    *,
    steps_per_cycle: int = STEPS_PER_CYCLE,
    progress: Progress | None = None,
) -> Sensitivity:
    """The quasi-static sensitivity of the diagram of each robot to each parameter.

    Args:
        params: The parameters and their values (:func:`reduced.experiment.params.parse_param`).
        robots: Baseline robots as (leg label [cm], model) pairs.
        grid: Amplitudes [rad] and ξ of every diagram.
        protocol: The baseline protocol.
        engine: Run the cells on this engine (see :func:`predict_diagram`).
        steps_per_cycle: Shapes per cycle of the rollout.
        progress: Called as ``progress(done, total)`` over the cells of all distinct diagrams.
    """
    bases, todo, skipped = plan(params, robots, grid, protocol)
    unique: dict[tuple, Variant] = {}
    for v in [*bases, *todo]:
        unique.setdefault(v.key(), v)
    groups: dict[Protocol, list[tuple]] = {}
    for key, v in unique.items():
        groups.setdefault(v.protocol, []).append(key)
    cells = len(grid.amplitudes) * len(grid.xis)
    total, done = cells * len(unique), 0
    diagrams: dict[tuple, Diagram] = {}
    for proto, keys in groups.items():
        report = None
        if progress is not None:

            def report(n: int, of: int, offset: int = done, size: int = len(keys)) -> None:
                progress(offset + round(n * size * cells / max(of, 1)), total)

        members = [(unique[k].label_cm, unique[k].model) for k in keys]
        d = predict_diagram(
            members, grid, proto, engine, steps_per_cycle=steps_per_cycle, progress=report
        )
        for i, key in enumerate(keys):
            diagrams[key] = d.select_index([i])
        done += len(keys) * cells
    return Sensitivity(
        params,
        references(params, bases),
        {b.leg_cm: diagrams[b.key()] for b in bases},
        [Entry(v.param, v.value, v.leg_cm, diagrams[v.key()]) for v in todo],
        skipped,
        grid,
    )
