"""Parsing of angles, lengths and grids typed by a person, for every command line.

Angles: ``0.785`` or ``0.785rad`` (radians), ``pi/4``, ``3pi/4``, ``3*pi/4``, ``-pi/6``,
``pi``, ``2pi``, ``45deg`` or ``45°``. Nothing is evaluated: each form is matched exactly.
Lists: ``a,b,c`` or ``START:STOP:STEP`` (STOP included when it lies on the grid).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable

import numpy as np

from reduced.errors import InvalidValue

_UNUM = r"(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"  # unsigned number
_NUM = r"[+-]?" + _UNUM
_PI = re.compile(rf"^(?P<sign>[+-]?)(?P<num>{_UNUM})?\s*\*?\s*pi(?:\s*/\s*(?P<den>{_UNUM}))?$")
_DEG = re.compile(rf"^(?P<num>{_NUM})\s*(?:deg|°)$")
_RAD = re.compile(rf"^(?P<num>{_NUM})\s*(?:rad)?$")


def parse_angle(text: str, name: str = "angle") -> float:
    """An angle [rad] from radians, ``pi/4``-style or ``45deg`` text."""
    s = str(text).strip().lower().replace("π", "pi")
    if m := _PI.match(s):
        num = float(m["num"]) if m["num"] else 1.0
        den = float(m["den"]) if m["den"] else 1.0
        if den == 0:
            raise InvalidValue(name, text, "division by zero")
        value = (-1.0 if m["sign"] == "-" else 1.0) * num * math.pi / den
    elif m := _DEG.match(s):
        value = math.radians(float(m["num"]))
    elif m := _RAD.match(s):
        value = float(m["num"])
    else:
        raise InvalidValue(name, text, "expected radians (0.79), pi/4-style or degrees (45deg)")
    if not math.isfinite(value):
        raise InvalidValue(name, text, "must be finite")
    return value


def parse_float(text: str, name: str = "value") -> float:
    """A finite plain number."""
    try:
        value = float(str(text).strip())
    except ValueError as err:
        raise InvalidValue(name, text, "expected a number") from err
    if not math.isfinite(value):
        raise InvalidValue(name, text, "must be finite")
    return value


def parse_list(
    text: str, name: str = "list", parse: Callable[[str, str], float] = parse_float
) -> np.ndarray:
    """Values from ``a,b,c`` or ``START:STOP:STEP`` (inclusive of STOP on the grid)."""
    s = str(text).strip()
    if not s:
        raise InvalidValue(name, text, "is empty")
    if ":" in s:
        parts = s.split(":")
        if len(parts) != 3:
            raise InvalidValue(name, text, "a range is START:STOP:STEP")
        start, stop, step = (parse(p, name) for p in parts)
        if step <= 0:
            raise InvalidValue(name, text, "STEP must be > 0")
        if stop < start:
            raise InvalidValue(name, text, "STOP must be ≥ START")
        count = math.floor((stop - start) / step + 1e-9) + 1
        if count > 100_000:
            raise InvalidValue(name, text, f"{count} values is too many")
        return np.round(start + step * np.arange(count), 12)
    values = [parse(p, name) for p in s.split(",") if p.strip()]
    if not values:
        raise InvalidValue(name, text, "is empty")
    return np.array(values)


def parse_angle_list(text: str, name: str = "amplitudes") -> np.ndarray:
    """Angles [rad] from a comma list or range, each in any :func:`parse_angle` notation."""
    return parse_list(text, name, parse_angle)


def parse_leg_cm(text: str, name: str = "--leg") -> float:
    """A leg length in centimetres (≥ 0), as typed after ``--leg``."""
    value = parse_float(text, name)
    if value < 0:
        raise InvalidValue(name, text, "leg length must be ≥ 0 cm")
    return value


def format_angle(value: float | None, digits: int = 4) -> str:
    """An angle as every command prints it: ``0.7854 rad (45.0°)``; ``none`` for None/NaN."""
    if value is None or not math.isfinite(value):
        return "none"
    return f"{value:.{digits}f} rad ({math.degrees(value):.1f}°)"
