"""The text ``righting plan`` prints (its ``--json`` is the same data, one object)."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

from reduced.model.units import format_angle


def plan_lines(result: Mapping[str, Any]) -> Iterator[str]:
    """The plan's escalation ladder, attempt by attempt, and the file written."""
    yield f"righting plan, legs {result['leg_cm']:g} cm: {len(result['attempts'])} attempts"
    for i, a in enumerate(result["attempts"]):
        ttr = a["predicted"].get("time_to_right_s")
        when = "n/a" if ttr is None else f"{ttr:.2f} s"
        yield (
            f"  {i}. {a['strategy']:<10} A {format_angle(a['A_rad'])}, ξ {a['xi']:g}, "
            f"{a['direction']}, deadline {a['deadline_s']:.1f} s (predicted time to right "
            f"{when}): {a['reason']}"
        )
    yield f"wrote {result['file']}"
